// PTM: inverse kinematics by hand, the analytic Jacobian against central
// differences, IK/FK round trips over the S1 workspace, and every failure
// status.
#include <gtest/gtest.h>

#include <random>

#include "dentibot/control/ptm.h"
#include "dentibot/control/ptm_workspace.h"

using namespace dentibot::control;

namespace {

PtmSolver nominalSolver(PtmSolverConfig cfg = {}) {
  const PtmGeometry g = ptmPublishedGeometry();
  return PtmSolver(g, PtmSolver::strokeAt(g, ptmNominalPose(), kPtmHalfStroke), cfg);
}

}  // namespace

TEST(PtmSolver, InverseKinematicsByHand) {
  const PtmSolver s = nominalSolver();
  // Identity pose: l1 = |a1 - b1| = |(-31.24, -44.33, -22.77)| mm.
  const StringLengths l = s.inverseKinematics(Transform::identity());
  EXPECT_NEAR(l[0], std::sqrt(31.24 * 31.24 + 44.33 * 44.33 + 22.77 * 22.77) * 1e-3, 1e-12);
  // Pure translation by (10, 0, 0) mm: l4 = |(-1.51+10-29.73, 8.10+35.22, -8.47-12.41)| mm.
  const StringLengths l2 = s.inverseKinematics(Transform::fromParts(Mat3::Identity(), Vec3(0.010, 0, 0)));
  EXPECT_NEAR(l2[3], std::sqrt(21.24 * 21.24 + 43.32 * 43.32 + 20.88 * 20.88) * 1e-3, 1e-12);
}

TEST(PtmSolver, AnalyticJacobianMatchesCentralDifferences) {
  const PtmSolver s = nominalSolver();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  const double h = 1e-7;
  for (int n = 0; n < 100; ++n) {
    PoseVector p = poseFromTransform(ptmNominalPose());
    p.p.head<3>() += Vec3(U(rng), U(rng), U(rng)) * 0.01;
    p.p.tail<3>() += Vec3(U(rng), U(rng), U(rng)) * 0.15;
    const PtmJacobian J = s.lengthJacobian(p, nullptr);
    for (int c = 0; c < 6; ++c) {
      PoseVector pp = p, pm = p;
      pp.p[c] += h;
      pm.p[c] -= h;
      const StringLengths fd = (s.inverseKinematics(pp) - s.inverseKinematics(pm)) / (2 * h);
      EXPECT_LT((J.col(c) - fd).norm(), 1e-7) << "column " << c;
    }
  }
}

TEST(PtmSolver, RoundTripOverS1Workspace) {
  const PtmSolver s = nominalSolver();
  const S1Workspace ws;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  int worst_iterations = 0;
  double worst_pos = 0.0, worst_ang = 0.0;
  for (int n = 0; n < 3000; ++n) {
    const double h = 0.5 * ws.height * U(rng);
    const double r = 0.5 * ws.diameter * std::sqrt(0.5 * (U(rng) + 1));
    const Transform T = s1WorkspacePose(ptmNominalPose(), h, r, kPi * U(rng), ws.tilt * U(rng), ws.tilt * U(rng),
                                        degToRad(5.0) * U(rng));
    const StringLengths l = s.inverseKinematics(T);
    ASSERT_TRUE(s.withinStroke(l)) << "S1 pose outside the stroke at sample " << n;
    // Warm start from the nominal pose (the farthest a warm start gets).
    const PtmSolution sol = s.forwardKinematics(l, poseFromTransform(ptmNominalPose()));
    ASSERT_EQ(sol.status, PtmStatus::kConverged) << toString(sol.status) << " at sample " << n;
    const Transform E = transformFromPose(sol.pose);
    worst_pos = std::max(worst_pos, (E.t - T.t).norm());
    worst_ang = std::max(worst_ang, rotationVector(E.R * T.R.transpose()).norm());
    worst_iterations = std::max(worst_iterations, sol.iterations);
  }
  EXPECT_LT(worst_pos, 1e-10);
  EXPECT_LT(worst_ang, 1e-8);
  EXPECT_LE(worst_iterations, 8);
}

TEST(PtmSolver, LandsOnTheTrueSolutionFrom20mmAway) {
  const PtmSolver s = nominalSolver();
  std::mt19937 rng(13);
  std::normal_distribution<double> N(0, 1);
  const Transform T = ptmNominalPose();
  const StringLengths l = s.inverseKinematics(T);
  for (int n = 0; n < 1000; ++n) {
    PoseVector guess = poseFromTransform(T);
    guess.p.head<3>() += Vec3(N(rng), N(rng), N(rng)).normalized() * 0.020;
    const PtmSolution sol = s.forwardKinematics(l, guess);
    ASSERT_EQ(sol.status, PtmStatus::kConverged) << "guess " << n;
    EXPECT_LT((transformFromPose(sol.pose).t - T.t).norm(), 1e-10) << "guess " << n;
  }
}

TEST(PtmSolver, WarmStartConvergesInFewIterations) {
  const PtmSolver s = nominalSolver();
  // 10 ms at 2.5 mm/s and 1 deg/s between samples.
  Transform T = ptmNominalPose();
  PoseVector prev = poseFromTransform(T);
  T.t += Vec3(0.025e-3, 0, 0);
  T.R = rotX(degToRad(0.01)) * T.R;
  const PtmSolution sol = s.forwardKinematics(s.inverseKinematics(T), prev);
  ASSERT_TRUE(sol.ok());
  EXPECT_LE(sol.iterations, 3);
}

TEST(PtmSolver, ReportsOutOfStroke) {
  const PtmSolver s = nominalSolver();
  StringLengths l = s.stroke().nominal_length;
  l[2] += 0.0191;
  const PtmSolution sol = s.forwardKinematics(l, poseFromTransform(ptmNominalPose()));
  EXPECT_EQ(sol.status, PtmStatus::kOutOfStroke);
  EXPECT_FALSE(sol.ok());
  l[2] -= 2 * 0.0191;
  EXPECT_EQ(s.forwardKinematics(l, poseFromTransform(ptmNominalPose())).status, PtmStatus::kOutOfStroke);
}

TEST(PtmSolver, ReportsIterationLimit) {
  PtmSolverConfig cfg;
  cfg.max_iterations = 2;
  const PtmSolver s = nominalSolver(cfg);
  const Transform T = ptmNominalPose();
  PoseVector guess = poseFromTransform(T);
  guess.p[0] += 0.015;
  const PtmSolution sol = s.forwardKinematics(s.inverseKinematics(T), guess);
  EXPECT_EQ(sol.status, PtmStatus::kIterationLimit);
  EXPECT_EQ(sol.iterations, 2);
  EXPECT_GT(sol.residual, cfg.tolerance);
}

TEST(PtmSolver, ReportsSingularJacobian) {
  // All six strings on one anchor point: rotations about it change no length.
  PtmGeometry g = ptmPublishedGeometry();
  for (auto& a : g.a_A) a = Vec3::Zero();
  const PtmSolver s(g, PtmSolver::strokeAt(g, ptmNominalPose(), kPtmHalfStroke), PtmSolverConfig{});
  StringLengths l = s.stroke().nominal_length;
  l[0] += 1e-3;
  const PtmSolution sol = s.forwardKinematics(l, poseFromTransform(ptmNominalPose()));
  EXPECT_EQ(sol.status, PtmStatus::kSingular);
}

TEST(PtmSolver, RejectsNonFiniteInput) {
  const PtmSolver s = nominalSolver();
  StringLengths l = s.stroke().nominal_length;
  l[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(s.forwardKinematics(l, poseFromTransform(ptmNominalPose())).status, PtmStatus::kInvalidInput);
  PoseVector g = poseFromTransform(ptmNominalPose());
  g.p[3] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(s.forwardKinematics(s.stroke().nominal_length, g).status, PtmStatus::kInvalidInput);
}
