#include "dentibot/control/twist_mapping.h"

#include <Eigen/SVD>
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

  const Eigen::JacobiSVD<ArmJacobian> svd(Js, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec6 sigma = svd.singularValues();
  const double s_min = sigma[5];
  const double s_max = sigma[0];

  JointVelocitySolution out;
  out.sigma_min = s_min;
  out.condition = s_min > 0.0 ? s_max / s_min : std::numeric_limits<double>::infinity();
  double lambda2 = 0.0;
  if (s_min < config.sigma_threshold) {
    const double r = s_min / config.sigma_threshold;
    lambda2 = (1.0 - r * r) * config.max_damping * config.max_damping;
  }
  out.damping = std::sqrt(lambda2);

  const Vec6 ux = svd.matrixU().transpose() * xs;
  Vec6 scaled;
  for (int i = 0; i < 6; ++i) {
    const double s = sigma[i];
    const double den = s * s + lambda2;
    scaled[i] = den > 0.0 ? s / den * ux[i] : 0.0;
  }
  out.qdot = svd.matrixV() * scaled;
  return out;
}

}  // namespace dentibot::control
