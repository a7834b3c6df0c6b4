// TCP calibration of the file frame {F} in the flange frame {R} (SPEC 4.1).
//
// Pivot step: with the file tip held on one fixed point at N >= 4 arm
// orientations, the tip position t_R_tip in {R} solves, in the least-squares
// sense,
//     [R(1) - R(j)] t_R_tip = t(j) - t(1),   j = 2..N
// with (R(j), t(j)) = T_G_R of pose j. The fixed point in {G} and the
// per-pose residuals |R(j) t_R_tip + t(j) - p_G| come with the answer. A pose
// set whose rotations do not span enough directions (smallest singular value
// of the stacked matrix below a threshold) is rejected as degenerate.
//
// Two-file step: tips of a long file (t_RF1, working length L1) and a short
// file (t_RF2) give the file axis z_F = (t_RF1 - t_RF2)/|...| and the origin of
// {F}, t_R_F = t_RF1 - L1 z_F (top of the working part). x_F is the flange x
// axis made orthogonal to z_F (Gram-Schmidt; the y axis if x is too close to
// z_F); y_F = z_F x x_F.
//
// Units: m.
#pragma once

#include <cstdint>
#include <span>

#include "dentibot/control/spatial.h"

namespace dentibot::control {

enum class CalibrationStatus : std::uint8_t { kOk = 0, kTooFewPoses, kDegenerate, kInvalidInput };
const char* toString(CalibrationStatus status);

struct PivotCalibrationConfig {
  std::size_t min_poses = 4;
  double min_sigma = 0.05;  // smallest singular value of the stacked [R(1)-R(j)] (~3 deg of spread)
};

struct PivotCalibrationResult {
  CalibrationStatus status = CalibrationStatus::kInvalidInput;
  Vec3 t_R_tip = Vec3::Zero();    // tip in {R}
  Vec3 p_G_tip = Vec3::Zero();    // the fixed point in {G} (mean over poses)
  double rms_residual = 0.0;      // m
  double max_residual = 0.0;      // m
  double sigma_min = 0.0;         // of the stacked matrix
  bool ok() const { return status == CalibrationStatus::kOk; }
};

// poses: T_G_R at each orientation. residuals (optional, same size as poses):
// per-pose distance of the computed tip from the fixed point.
PivotCalibrationResult calibrateTipPoint(std::span<const Transform> poses, const PivotCalibrationConfig& config,
                                         std::span<double> residuals = {});

struct FileFrameResult {
  CalibrationStatus status = CalibrationStatus::kInvalidInput;
  Transform T_R_F;
  bool ok() const { return status == CalibrationStatus::kOk; }
};

// Combines the two tips; degenerate when the tips are closer than min_separation.
FileFrameResult fileFrameFromTips(const Vec3& t_R_tip_long, const Vec3& t_R_tip_short, double working_length_long,
                                  double min_separation = 1e-3);

}  // namespace dentibot::control
