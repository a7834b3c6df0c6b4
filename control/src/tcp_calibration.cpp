#include "dentibot/control/tcp_calibration.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace dentibot::control {

const char* toString(CalibrationStatus status) {
  switch (status) {
    case CalibrationStatus::kOk: return "ok";
    case CalibrationStatus::kTooFewPoses: return "too-few-poses";
    case CalibrationStatus::kDegenerate: return "degenerate";
    case CalibrationStatus::kInvalidInput: return "invalid-input";
  }
  return "unknown";
}

PivotCalibrationResult calibrateTipPoint(std::span<const Transform> poses, const PivotCalibrationConfig& config,
                                         std::span<double> residuals) {
  PivotCalibrationResult out;
  if (poses.size() < config.min_poses || poses.size() < 2) {
    out.status = CalibrationStatus::kTooFewPoses;
    return out;
  }
  for (const Transform& T : poses) {
    if (!T.R.allFinite() || !T.t.allFinite()) return out;
  }
  // Normal equations of the stacked system, accumulated block by block.
  Mat3 AtA = Mat3::Zero();
  Vec3 Atb = Vec3::Zero();
  const Transform& T1 = poses[0];
  for (std::size_t j = 1; j < poses.size(); ++j) {
    const Mat3 A = T1.R - poses[j].R;
    const Vec3 b = poses[j].t - T1.t;
    AtA += A.transpose() * A;
    Atb += A.transpose() * b;
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(AtA);
  out.sigma_min = std::sqrt(std::fmax(0.0, eig.eigenvalues()[0]));
  if (out.sigma_min < config.min_sigma) {
    out.status = CalibrationStatus::kDegenerate;
    return out;
  }
  out.t_R_tip = AtA.ldlt().solve(Atb);

  Vec3 mean = Vec3::Zero();
  for (const Transform& T : poses) mean += T.apply(out.t_R_tip);
  mean /= static_cast<double>(poses.size());
  out.p_G_tip = mean;
  double sum2 = 0.0;
  for (std::size_t j = 0; j < poses.size(); ++j) {
    const double r = (poses[j].apply(out.t_R_tip) - mean).norm();
    if (j < residuals.size()) residuals[j] = r;
    sum2 += r * r;
    out.max_residual = std::fmax(out.max_residual, r);
  }
  out.rms_residual = std::sqrt(sum2 / static_cast<double>(poses.size()));
  out.status = CalibrationStatus::kOk;
  return out;
}

FileFrameResult fileFrameFromTips(const Vec3& t_R_tip_long, const Vec3& t_R_tip_short, double working_length_long,
                                  double min_separation) {
  FileFrameResult out;
  if (!t_R_tip_long.allFinite() || !t_R_tip_short.allFinite() || !(working_length_long > 0.0)) return out;
  const Vec3 d = t_R_tip_long - t_R_tip_short;
  if (d.norm() < min_separation) {
    out.status = CalibrationStatus::kDegenerate;
    return out;
  }
  const Vec3 z = d.normalized();
  Vec3 ref = Vec3::UnitX();
  if (std::fabs(ref.dot(z)) > 0.9) ref = Vec3::UnitY();
  const Vec3 x = (ref - ref.dot(z) * z).normalized();
  const Vec3 y = z.cross(x);
  out.T_R_F.R.col(0) = x;
  out.T_R_F.R.col(1) = y;
  out.T_R_F.R.col(2) = z;
  out.T_R_F.t = t_R_tip_long - working_length_long * z;
  out.status = CalibrationStatus::kOk;
  return out;
}

}  // namespace dentibot::control
