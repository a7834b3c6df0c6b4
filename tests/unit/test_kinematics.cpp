// Meca500 kinematics against independent answers: the published sanity pose,
// a second formulation of the arm (URDF-style product of joint rotations and
// link offsets, derived by hand from the arm's zero pose), and central finite
// differences for the Jacobian.
#include <gtest/gtest.h>

#include <random>

#include "dentibot/control/meca500_kinematics.h"
#include "dentibot/control/twist_mapping.h"

using namespace dentibot::control;

namespace {

// The arm as a URDF would state it: at q = 0 every intermediate frame is
// parallel to the base; joint axes and offsets read off the zero pose
// (joint 1 about z at the base, 2 and 3 about y at heights 135 and 270 mm,
// 4 about x at height 308 mm, 5 about y 120 mm forward, 6 about x 70 mm
// further), then the flange is turned so that its z points along +x.
Transform urdfForwardKinematics(const JointVector& q) {
  auto trans = [](double x, double y, double z) { return Transform::fromParts(Mat3::Identity(), Vec3(x, y, z)); };
  auto rot = [](const Mat3& R) { return Transform::fromParts(R, Vec3::Zero()); };
  return rot(rotZ(q[0])) * trans(0, 0, 0.135) * rot(rotY(q[1])) * trans(0, 0, 0.135) * rot(rotY(q[2])) *
         trans(0, 0, 0.038) * rot(rotX(q[3])) * trans(0.120, 0, 0) * rot(rotY(q[4])) * trans(0.070, 0, 0) *
         rot(rotX(q[5])) * rot(rotY(kPi / 2));
}

JointVector randomJoints(std::mt19937& rng, const ArmModel& arm) {
  JointVector q;
  for (int i = 0; i < 6; ++i) {
    const auto& l = arm.limits[static_cast<std::size_t>(i)];
    const double lo = i == 5 ? -kPi : l.min, hi = i == 5 ? kPi : l.max;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

}  // namespace

TEST(Meca500Kinematics, ZeroPoseMatchesDatasheet) {
  const ArmModel arm = meca500R3Nominal();
  const Transform T = forwardKinematics(arm, JointVector::Zero());
  EXPECT_NEAR(T.t.x(), 0.190, 1e-12);
  EXPECT_NEAR(T.t.y(), 0.000, 1e-12);
  EXPECT_NEAR(T.t.z(), 0.308, 1e-12);
  EXPECT_NEAR((T.R.col(2) - Vec3::UnitX()).norm(), 0.0, 1e-12);  // flange z along base +x
}

TEST(Meca500Kinematics, AgreesWithUrdfFormulation) {
  const ArmModel arm = meca500R3Nominal();
  std::mt19937 rng(42);
  double worst_t = 0.0, worst_R = 0.0;
  for (int n = 0; n < 2000; ++n) {
    const JointVector q = randomJoints(rng, arm);
    const Transform a = forwardKinematics(arm, q);
    const Transform b = urdfForwardKinematics(q);
    worst_t = std::max(worst_t, (a.t - b.t).norm());
    worst_R = std::max(worst_R, (a.R - b.R).norm());
  }
  EXPECT_LT(worst_t, 1e-9);
  EXPECT_LT(worst_R, 1e-9);
}

// The chain's frames against the URDF formulation's joints: frame i-1's
// origin lies on joint i's axis and its z is that axis; the last frame is
// the flange.
TEST(Meca500Kinematics, ChainFramesLieOnTheUrdfJointAxes) {
  const ArmModel arm = meca500R3Nominal();
  const ArmKinematics kin(arm);
  std::mt19937 rng(7);
  auto trans = [](double x, double y, double z) { return Transform::fromParts(Mat3::Identity(), Vec3(x, y, z)); };
  auto rot = [](const Mat3& R) { return Transform::fromParts(R, Vec3::Zero()); };
  double worst = 0.0;
  for (int n = 0; n < 500; ++n) {
    const JointVector q = n == 0 ? JointVector::Zero() : randomJoints(rng, arm);
    // Joint i's point and axis in {G}, from the URDF chain up to that joint.
    std::array<Transform, 6> before;
    before[0] = Transform::identity();
    before[1] = rot(rotZ(q[0])) * trans(0, 0, 0.135);
    before[2] = before[1] * rot(rotY(q[1])) * trans(0, 0, 0.135);
    before[3] = before[2] * rot(rotY(q[2])) * trans(0, 0, 0.038);
    before[4] = before[3] * rot(rotX(q[3])) * trans(0.120, 0, 0);
    before[5] = before[4] * rot(rotY(q[4])) * trans(0.070, 0, 0);
    const std::array<Vec3, 6> axis_local = {Vec3::UnitZ(), Vec3::UnitY(), Vec3::UnitY(),
                                            Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitX()};
    const auto frames = kin.frames(q);
    for (std::size_t i = 0; i < 6; ++i) {
      const Vec3 p = before[i].t, a = before[i].R * axis_local[i];
      const Vec3 o = frames[i].t, z = frames[i].R.col(2);
      worst = std::max(worst, ((o - p) - a * a.dot(o - p)).norm());  // distance of o from the axis
      worst = std::max(worst, z.cross(a).norm());                    // z parallel to the axis
    }
    const Transform flange = kin.forward(q);
    worst = std::max(worst, (frames[6].t - flange.t).norm() + (frames[6].R - flange.R).norm());
    worst = std::max(worst, (frames[0].t.norm() + (frames[0].R - Mat3::Identity()).norm()));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Meca500Kinematics, JacobianMatchesCentralDifferences) {
  const ArmModel arm = meca500R3Nominal();
  std::mt19937 rng(7);
  const double h = 1e-6;
  for (int n = 0; n < 200; ++n) {
    const JointVector q = randomJoints(rng, arm);
    const ArmKinematicsState s = forwardKinematicsWithJacobian(arm, q);
    EXPECT_LT((s.T_G_R.t - forwardKinematics(arm, q).t).norm(), 1e-15);
    for (int j = 0; j < 6; ++j) {
      JointVector qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const Transform Tp = forwardKinematics(arm, qp), Tm = forwardKinematics(arm, qm);
      const Vec3 v_fd = (Tp.t - Tm.t) / (2 * h);
      // Angular velocity: (dR/dq) R^T is skew([w]).
      const Mat3 W = (Tp.R - Tm.R) / (2 * h) * s.T_G_R.R.transpose();
      const Vec3 w_fd(W(2, 1), W(0, 2), W(1, 0));
      EXPECT_LT((s.J_G_R.block<3, 1>(0, j) - v_fd).norm(), 1e-8) << "joint " << j;
      EXPECT_LT((s.J_G_R.block<3, 1>(3, j) - w_fd).norm(), 1e-8) << "joint " << j;
    }
  }
}

TEST(TwistMapping, FileTwistRoundTripsThroughJointVelocities) {
  const ArmModel arm = meca500R3Nominal();
  // A well-conditioned working pose and a TCP 20 mm off the flange axis.
  JointVector q;
  q << 0.1, 0.3, -0.2, 0.4, 0.9, -0.3;
  const Transform T_R_F = Transform::fromParts(rotX(0.3) * rotY(-0.2), Vec3(0.02, -0.01, 0.11));
  const ArmKinematicsState s = forwardKinematicsWithJacobian(arm, q);
  Twist twist_F;
  twist_F.v = Vec3(0.004, -0.002, 0.003);
  twist_F.w = Vec3(0.02, 0.05, -0.01);
  const Twist t_G_R = flangeTwistFromFileTwist(twist_F, s.T_G_R, T_R_F);
  const JointVelocitySolution sol = dampedInverse(s.J_G_R, t_G_R, DampedInverseConfig{});
  EXPECT_EQ(sol.damping, 0.0);

  // Independent check: integrate the joint velocities for a tiny time step
  // and read the motion of the file frame off forward kinematics.
  const double dt = 1e-6;
  const Transform F0 = forwardKinematics(arm, q) * T_R_F;
  const Transform F1 = forwardKinematics(arm, q + sol.qdot * dt) * T_R_F;
  const Vec3 v_F = F0.R.transpose() * (F1.t - F0.t) / dt;
  const Vec3 w_F = rotationVector(F0.R.transpose() * F1.R) / dt;
  EXPECT_LT((v_F - twist_F.v).norm(), 1e-8);
  EXPECT_LT((w_F - twist_F.w).norm(), 1e-6);
}

TEST(TwistMapping, DampedInverseStaysBoundedAtWristSingularity) {
  const ArmModel arm = meca500R3Nominal();
  JointVector q;
  q << 0.0, 0.2, 0.3, 0.5, 0.0, 0.2;  // q5 = 0: joints 4 and 6 aligned
  const ArmKinematicsState s = forwardKinematicsWithJacobian(arm, q);
  Twist t;
  t.w = s.T_G_R.R * Vec3(0.0, 0.1, 0.0);  // about flange y: a rotation the aligned wrist cannot make
  const JointVelocitySolution sol = dampedInverse(s.J_G_R, t, DampedInverseConfig{});
  // sigma_min comes from the eigenvalues of J^T J: its floor is about
  // sqrt(eps) * sigma_max ~ 1e-8, far below the 0.04 where damping starts.
  EXPECT_LT(sol.sigma_min, 1e-6);
  EXPECT_GT(sol.damping, 0.0);
  EXPECT_TRUE(sol.qdot.allFinite());
  // With the damping ramp lambda^2 = (1 - (s/eps)^2) lambda_max^2 and
  // eps = lambda_max (the defaults), every singular direction is amplified by
  // s / (s^2 + lambda^2) <= 1 / eps, so |qdot| <= |x_scaled| / eps.
  const DampedInverseConfig cfg;
  ASSERT_EQ(cfg.sigma_threshold, cfg.max_damping);
  const double bound = t.w.norm() / cfg.sigma_threshold + 1e-12;
  EXPECT_LE(sol.qdot.norm(), bound);

  // Approaching the singularity the undamped solution would grow as 1/q5;
  // the damped one stays below the same bound all the way in.
  for (double q5 : {0.2, 0.05, 0.01, 1e-3, 1e-5}) {
    q[4] = q5;
    const ArmKinematicsState s2 = forwardKinematicsWithJacobian(arm, q);
    const JointVelocitySolution sol2 = dampedInverse(s2.J_G_R, t, cfg);
    EXPECT_LE(sol2.qdot.norm(), bound) << "q5 = " << q5;
  }
}

TEST(Meca500Kinematics, JointLimitsAreData) {
  const ArmModel arm = meca500R3Nominal();
  JointVector q = JointVector::Zero();
  EXPECT_TRUE(withinJointLimits(arm, q));
  q[1] = degToRad(91.0);
  EXPECT_FALSE(withinJointLimits(arm, q));
  q[1] = 0.0;
  q[2] = degToRad(-136.0);
  EXPECT_FALSE(withinJointLimits(arm, q));
  EXPECT_NEAR(arm.limits[5].max_speed, degToRad(500.0), 1e-15);
}
