#include "dentibot/control/twist_mapping.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace dentibot::control {

Twist flangeTwistFromFileTwist(const Twist& twist_F, const Transform& T_G_R, const Transform& T_R_F) {
  const Transform T_G_F = T_G_R * T_R_F;
  Twist out;
  out.w = T_G_F.R * twist_F.w;
  out.v = T_G_F.R * twist_F.v + out.w.cross(T_G_R.t - T_G_F.t);
  return out;
}

JointVelocitySolution dampedInverse(const ArmJacobian& J_G_R, const Twist& twist_G_R,
                                    const DampedInverseConfig& config) {
  const double inv_L = 1.0 / config.length_scale;
  ArmJacobian Js = J_G_R;
  Js.topRows<3>() *= inv_L;
  Vec6 xs;
  xs << twist_G_R.v * inv_L, twist_G_R.w;

  // Singular values from the eigenvalues of Js^T Js (6x6, symmetric); the
  // damped solution from one LDLT solve of (Js^T Js + lambda^2 I) qdot = Js^T xs,
  // which equals sum_i s_i / (s_i^2 + lambda^2) (u_i . xs) v_i of the SVD form.
  const Mat6 JtJ = Js.transpose() * Js;
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(JtJ, Eigen::EigenvaluesOnly);
  const double s_min = std::sqrt(std::fmax(0.0, eig.eigenvalues()[0]));
  const double s_max = std::sqrt(std::fmax(0.0, eig.eigenvalues()[5]));

  JointVelocitySolution out;
  out.sigma_min = s_min;
  out.condition = s_min > 0.0 ? s_max / s_min : std::numeric_limits<double>::infinity();
  double lambda2 = 0.0;
  if (s_min < config.sigma_threshold) {
    const double r = s_min / config.sigma_threshold;
    lambda2 = (1.0 - r * r) * config.max_damping * config.max_damping;
  }
  out.damping = std::sqrt(lambda2);
  out.qdot = (JtJ + lambda2 * Mat6::Identity()).ldlt().solve(Js.transpose() * xs);
  return out;
}

}  // namespace dentibot::control
