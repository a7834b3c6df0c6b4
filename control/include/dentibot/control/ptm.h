// Patient tracking module (PTM): six string potentiometers from base points
// b_i on the PTM base {B} to anchor points a_i on the teeth brace {A}.
//
// Inverse kinematics: l_i = || R_B_A a_i + t_B_A - b_i ||.
// Forward kinematics: Newton-Raphson on p = (x, y, z, phi, psi, theta) of {A}
// in {B} (spatial.h Euler convention) with the analytic Jacobian dl/dp, a warm
// start, bounded iterations and a status for every solve. Lengths outside the
// pots' stroke are rejected before solving; a Jacobian whose reciprocal
// condition number falls below a threshold is reported as singular; a solve
// that does not reach the tolerance within the iteration bound is reported as
// such. A solve never returns a silent wrong pose: only kConverged carries a
// pose to use.
//
// Units: m, rad.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/control/spatial.h"

namespace dentibot::control {

constexpr int kPtmStrings = 6;
using StringLengths = Eigen::Matrix<double, kPtmStrings, 1>;
using PtmJacobian = Eigen::Matrix<double, kPtmStrings, 6>;  // dl/dp

struct PtmGeometry {
  std::array<Vec3, kPtmStrings> a_A;  // anchor joints in {A}
  std::array<Vec3, kPtmStrings> b_B;  // string exits on the base in {B}
};

// The published 1-1-1-1-1-1 geometry (SPEC 5).
PtmGeometry ptmPublishedGeometry();

// The nominal (initialisation) pose of {A} in {B}: file tip at the centre of
// the S1 cylinder. Chosen and justified in docs/ptm-nominal-pose.md.
Transform ptmNominalPose();
// The string pots' travel about their lengths at the nominal pose: +-19 mm
// (a 38 mm stroke), defined here once.
constexpr double kPtmHalfStroke = 0.019;  // m

enum class PtmStatus : std::uint8_t {
  kConverged = 0,
  kIterationLimit,  // tolerance not reached within max_iterations
  kSingular,        // Jacobian (column-scaled) reciprocal condition below threshold
  kOutOfStroke,     // a measured length lies outside its pot's stroke
  kInvalidInput,    // non-finite length or guess
};
const char* toString(PtmStatus status);

struct PtmSolverConfig {
  double tolerance = 1e-13;         // m, on ||l_meas - IK(p)|| (1e-10 mm, as published)
  int max_iterations = 25;
  double singular_rcond = 1e-7;     // on dl/dp with the angle columns scaled by angle_scale
  double angle_scale = 0.02;        // m per rad used for that scaling
  double max_step_translation = 0.02;  // m, per Newton step (keeps the iteration in the basin)
  double max_step_rotation = 0.35;     // rad, per Newton step
};

// Stroke of each pot: it may lengthen or shorten by half_stroke from the
// length it had at the nominal pose.
struct PtmStroke {
  StringLengths nominal_length = StringLengths::Zero();
  double half_stroke = kPtmHalfStroke;  // m
};

struct PtmSolution {
  PtmStatus status = PtmStatus::kInvalidInput;
  PoseVector pose;          // the converged pose (or the last iterate, for diagnosis only)
  int iterations = 0;
  double residual = 0.0;    // m, ||l_meas - IK(pose)||
  double rcond = 0.0;       // last (scaled) Jacobian: LU pivot ratio, or the reciprocal
                            // condition estimate when that ratio is small
  bool ok() const { return status == PtmStatus::kConverged; }
};

class PtmSolver {
 public:
  PtmSolver(const PtmGeometry& geometry, const PtmStroke& stroke, const PtmSolverConfig& config);

  // Stroke centred on the lengths at the nominal pose.
  static PtmStroke strokeAt(const PtmGeometry& geometry, const Transform& T_B_A_nominal, double half_stroke);

  StringLengths inverseKinematics(const Transform& T_B_A) const;
  StringLengths inverseKinematics(const PoseVector& pose) const;

  // Analytic dl/dp at pose; also returns the lengths there.
  PtmJacobian lengthJacobian(const PoseVector& pose, StringLengths* lengths) const;

  // Forward kinematics from measured lengths, warm-started at guess.
  PtmSolution forwardKinematics(const StringLengths& measured, const PoseVector& guess) const;

  bool withinStroke(const StringLengths& lengths) const;

  const PtmGeometry& geometry() const { return geometry_; }
  const PtmStroke& stroke() const { return stroke_; }
  const PtmSolverConfig& config() const { return config_; }

 private:
  PtmGeometry geometry_;
  PtmStroke stroke_;
  PtmSolverConfig config_;
};

// The published PTM's stroke: kPtmHalfStroke about the nominal pose's lengths.
PtmStroke ptmPublishedStroke();

}  // namespace dentibot::control
