// Mapping a twist commanded at the file frame {F} to joint velocities.
//
// SPEC 4: qdot = J(q)^-1 * (twist moved to the flange). J is the geometric
// Jacobian of the flange ORIGIN in {G} (meca500_kinematics.h), so a twist given
// at {F} (components in {F}) is first rotated into {G} and its linear part is
// moved from the origin of {F} to the origin of {R}:
//     w_G   = R_G_F * w_F
//     v_G_R = R_G_F * v_F + w_G x (t_G_R - t_G_F)
//
// The inverse is a damped least-squares (DLS) inverse on a scaled Jacobian:
// linear rows are divided by a characteristic length so that metres and
// radians weigh alike; the damping grows smoothly from 0 as the smallest
// singular value falls below a threshold (Maciejewski & Klein), so the joint
// velocities stay bounded at singularities. The result reports the smallest
// singular value, the condition number and the damping used. Singular values
// come from the eigenvalues of J^T J, so the smallest one is resolved down to
// about sqrt(machine epsilon) * sigma_max (~1e-8), far below the threshold.
#pragma once

#include "dentibot/control/meca500_kinematics.h"

namespace dentibot::control {

// Twist of the flange origin in {G} from a twist at {F} in {F}.
Twist flangeTwistFromFileTwist(const Twist& twist_F, const Transform& T_G_R, const Transform& T_R_F);

struct DampedInverseConfig {
  double length_scale = 0.1;       // m: divides the linear rows of J and of the twist
  double sigma_threshold = 0.04;   // smallest scaled singular value below which damping starts
  double max_damping = 0.04;       // lambda at sigma_min = 0
};

struct JointVelocitySolution {
  JointVector qdot = JointVector::Zero();  // rad/s
  double sigma_min = 0.0;                  // of the scaled Jacobian
  double condition = 0.0;                  // sigma_max / sigma_min (inf when singular)
  double damping = 0.0;                    // lambda actually used
};

JointVelocitySolution dampedInverse(const ArmJacobian& J_G_R, const Twist& twist_G_R,
                                    const DampedInverseConfig& config);

}  // namespace dentibot::control
