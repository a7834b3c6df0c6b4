// bench_control: timings of the control core, and the same FK + Jacobian
// with Orocos KDL on the same chain (agreement checked before timing).
// Numbers, not assertions. Ratios are printed at the end.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "dentibot/control/gravity_compensation.h"
#include "dentibot/control/hybrid_controller.h"
#include "dentibot/control/meca500_kinematics.h"
#include "dentibot/control/patient_pose_estimator.h"
#include "dentibot/control/patient_pose_filter.h"
#include "dentibot/control/ptm.h"
#include "dentibot/control/system_geometry.h"
#include "dentibot/control/twist_mapping.h"

using namespace dentibot::control;

namespace {

std::vector<JointVector> randomConfigs(int n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-1.5, 1.5);
  std::vector<JointVector> qs(static_cast<std::size_t>(n));
  for (auto& q : qs)
    for (int i = 0; i < 6; ++i) q[i] = U(rng);
  return qs;
}

const std::vector<JointVector>& configs() {
  static const std::vector<JointVector> qs = randomConfigs(1024);
  return qs;
}

KDL::Chain kdlChain(const ArmModel& arm) {
  KDL::Chain chain;
  for (const DhRow& r : arm.dh) {
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(r.a, r.alpha, r.d, r.theta_offset)));
  }
  return chain;
}

struct KdlSolvers {
  KDL::Chain chain = kdlChain(meca500R3Nominal());
  KDL::ChainFkSolverPos_recursive fk{chain};
  KDL::ChainJntToJacSolver jac{chain};
  KDL::JntArray q{6};
  KDL::Frame frame;
  KDL::Jacobian J{6};
};

void setJoints(KDL::JntArray& k, const JointVector& q) {
  for (int i = 0; i < 6; ++i) k(static_cast<unsigned>(i)) = q[i];
}

// Agreement with KDL, checked once before any timing.
double kdlDisagreement() {
  KdlSolvers s;
  const ArmModel arm = meca500R3Nominal();
  double worst = 0.0;
  for (const auto& q : configs()) {
    setJoints(s.q, q);
    s.fk.JntToCart(s.q, s.frame);
    s.jac.JntToJac(s.q, s.J);
    const ArmKinematicsState ours = forwardKinematicsWithJacobian(arm, q);
    for (int i = 0; i < 3; ++i) worst = std::max(worst, std::fabs(ours.T_G_R.t[i] - s.frame.p(i)));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) worst = std::max(worst, std::fabs(ours.T_G_R.R(i, j) - s.frame.M(i, j)));
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        worst = std::max(worst, std::fabs(ours.J_G_R(i, j) - s.J(static_cast<unsigned>(i), static_cast<unsigned>(j))));
  }
  return worst;
}

void BM_Fk(benchmark::State& st) {
  const ArmKinematics arm(meca500R3Nominal());
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(arm.forward(configs()[i++ & 1023]));
  }
}
BENCHMARK(BM_Fk);

void BM_FkJacobian(benchmark::State& st) {
  const ArmKinematics arm(meca500R3Nominal());
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(arm.forwardWithJacobian(configs()[i++ & 1023]));
  }
}
BENCHMARK(BM_FkJacobian);

void BM_KdlFk(benchmark::State& st) {
  KdlSolvers s;
  std::size_t i = 0;
  for (auto _ : st) {
    setJoints(s.q, configs()[i++ & 1023]);
    s.fk.JntToCart(s.q, s.frame);
    benchmark::DoNotOptimize(s.frame);
  }
}
BENCHMARK(BM_KdlFk);

void BM_KdlFkJacobian(benchmark::State& st) {
  KdlSolvers s;
  std::size_t i = 0;
  for (auto _ : st) {
    setJoints(s.q, configs()[i++ & 1023]);
    s.fk.JntToCart(s.q, s.frame);
    s.jac.JntToJac(s.q, s.J);
    benchmark::DoNotOptimize(s.frame);
    benchmark::DoNotOptimize(s.J);
  }
}
BENCHMARK(BM_KdlFkJacobian);

void BM_DampedInverse(benchmark::State& st) {
  const ArmModel arm = meca500R3Nominal();
  const ArmKinematicsState ks = forwardKinematicsWithJacobian(arm, configs()[3]);
  const Twist t{Vec3(0.001, 0.002, -0.001), Vec3(0.01, 0.0, 0.02)};
  for (auto _ : st) benchmark::DoNotOptimize(dampedInverse(ks.J_G_R, t, DampedInverseConfig{}));
}
BENCHMARK(BM_DampedInverse);

// Warm-started PTM forward kinematics: the previous 10 ms sample's pose as
// the guess, patient moving at 2.5 mm/s and 1 deg/s.
void BM_PtmForwardWarmStart(benchmark::State& st) {
  const PtmGeometry g = ptmPublishedGeometry();
  const PtmSolver s(g, PtmSolver::strokeAt(g, ptmNominalPose(), kPtmHalfStroke), PtmSolverConfig{});
  Transform T1 = ptmNominalPose();
  T1.t += Vec3(0.025e-3, 0.0, 0.0);
  T1.R = rotX(degToRad(0.01)) * T1.R;
  const StringLengths l = s.inverseKinematics(T1);
  const PoseVector guess = poseFromTransform(ptmNominalPose());
  int iterations = 0;
  for (auto _ : st) {
    const PtmSolution sol = s.forwardKinematics(l, guess);
    iterations = sol.iterations;
    benchmark::DoNotOptimize(sol);
  }
  st.counters["newton_iterations"] = iterations;
}
BENCHMARK(BM_PtmForwardWarmStart);

// One full inner-loop control step: PTM FK + wrench processing (gravity
// compensation, move to {F}) + outer loop every 5th step + PD + twist -> qdot.
void BM_ControlStep(benchmark::State& st) {
  const ArmKinematics arm(meca500R3Nominal());
  const SystemGeometry geo = nominalSystemGeometry();
  const PtmGeometry g = ptmPublishedGeometry();
  const PtmSolver ptm(g, PtmSolver::strokeAt(g, ptmNominalPose(), kPtmHalfStroke), PtmSolverConfig{});
  const ControlParameters params = ControlParameters::published();
  GravityParams grav;
  grav.w_G = Vec3(0, 0, -3.9);
  grav.centroid_S = Vec3(0, 0, 0.05);
  HybridState hs;
  JointVector q;
  q << 0.0, 0.26, 0.44, 0.0, 0.87, 0.0;
  Transform T1 = ptmNominalPose();
  T1.t += Vec3(0.025e-3, 0.0, 0.0);
  const StringLengths l = ptm.inverseKinematics(T1);
  const PoseVector guess = poseFromTransform(ptmNominalPose());
  const Transform T_F_P_d = geo.toothInFile(ptmNominalPose());
  const Wrench raw{Vec3(0.1, -0.2, -3.5), Vec3(0.01, 0.002, 0.0)};
  int tick = 0;
  for (auto _ : st) {
    const PtmSolution sol = ptm.forwardKinematics(l, guess);
    const ArmKinematicsState ks = arm.forwardWithJacobian(q);
    const Wrench w_S = compensateGravity(grav, raw, ks.T_G_R.R);
    const Wrench w_F = wrenchToFrame(w_S, geo.T_F_S());
    if (tick++ % 5 == 0) outerLoopStep(params, ControlScheme::kHybrid, OuterLoopInputs{w_F, Vec6::Zero()}, hs);
    const Twist tw = innerLoopStep(params, ControlScheme::kHybrid,
                                   InnerLoopInputs{geo.toothInFile(transformFromPose(sol.pose)), T_F_P_d}, hs);
    benchmark::DoNotOptimize(dampedInverse(ks.J_G_R, flangeTwistFromFileTwist(tw, ks.T_G_R, geo.T_R_F), DampedInverseConfig{}));
  }
}
BENCHMARK(BM_ControlStep);

// The tooth's pose in the world from one PTM solution: the Kalman
// estimator's update reading the PTM's pose (the PTM's covariance from its
// Jacobian, predict, correct) and reading the strings' cells (the
// default), and the alpha-beta tracker's, on a jaw moving at 2.5 mm/s.
Transform movingAnchor(int k) {
  Transform T = ptmNominalPose();
  const double t = 0.01 * (k % 400);
  T.t += Vec3(2.5e-3 * t, 0.0, 0.0);
  T.R = rotY(degToRad(0.5) * t) * T.R;
  return T;
}

void BM_PoseEstimatorUpdate(benchmark::State& st) {
  const SystemGeometry geo = nominalSystemGeometry();
  PatientPoseEstimator est(ptmPublishedGeometry(), geo.T_A_P);
  const Transform T_G_B = Transform::fromParts(rotZ(0.3), Vec3(0.2, 0.0, 0.1));
  int k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(est.update(T_G_B, movingAnchor(k++), 0.01));
  }
}
BENCHMARK(BM_PoseEstimatorUpdate);

void BM_PoseEstimatorUpdateStringCells(benchmark::State& st) {
  // The same with the six strings read as their quantisers' cells (the
  // estimator's default), the lengths rounded to the pots' 0.2 mm.
  const SystemGeometry geo = nominalSystemGeometry();
  PatientPoseEstimatorConfig cfg;
  cfg.measurement = StringMeasurement::kStringCells;
  PatientPoseEstimator est(ptmPublishedGeometry(), geo.T_A_P, cfg);
  const PtmSolver ptm(ptmPublishedGeometry(), ptmPublishedStroke(), PtmSolverConfig{});
  const Transform T_G_B = Transform::fromParts(rotZ(0.3), Vec3(0.2, 0.0, 0.1));
  int k = 0;
  for (auto _ : st) {
    const Transform T_B_A = movingAnchor(k++);
    StringLengths l = ptm.inverseKinematics(T_B_A);
    for (int i = 0; i < kPtmStrings; ++i) l[i] = std::round(l[i] / 0.2e-3) * 0.2e-3;
    benchmark::DoNotOptimize(est.update(T_G_B, T_B_A, l, 0.01));
  }
}
BENCHMARK(BM_PoseEstimatorUpdateStringCells);

void BM_AlphaBetaTrackerUpdate(benchmark::State& st) {
  const SystemGeometry geo = nominalSystemGeometry();
  PatientPoseFilter f;
  const Transform T_G_B = Transform::fromParts(rotZ(0.3), Vec3(0.2, 0.0, 0.1));
  int k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(f.update(T_G_B * movingAnchor(k++) * geo.T_A_P, 0.01));
  }
}
BENCHMARK(BM_AlphaBetaTrackerUpdate);

// Collects the mean real time per iteration of each benchmark for the ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Iteration) ns_[r.benchmark_name()] = r.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  double ns(const std::string& name) const {
    const auto it = ns_.find(name);
    return it == ns_.end() ? 0.0 : it->second;
  }

 private:
  std::map<std::string, double> ns_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const double disagreement = kdlDisagreement();
  std::printf("KDL agreement over %zu configurations: max |difference| %.3g (m for positions, 1 for rotations)\n",
              configs().size(), disagreement);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double fk = reporter.ns("BM_Fk"), kfk = reporter.ns("BM_KdlFk");
  const double fkj = reporter.ns("BM_FkJacobian"), kfkj = reporter.ns("BM_KdlFkJacobian");
  if (fk > 0 && kfk > 0) std::printf("ratio KDL / ours, FK:            %.2f x\n", kfk / fk);
  if (fkj > 0 && kfkj > 0) std::printf("ratio KDL / ours, FK + Jacobian: %.2f x\n", kfkj / fkj);
  const double kalman = reporter.ns("BM_PoseEstimatorUpdate"), ab = reporter.ns("BM_AlphaBetaTrackerUpdate");
  const double step = reporter.ns("BM_ControlStep");
  if (kalman > 0 && ab > 0) std::printf("ratio Kalman estimator / alpha-beta tracker, one update: %.2f x\n", kalman / ab);
  if (kalman > 0 && step > 0) std::printf("Kalman update / one control step: %.2f x\n", kalman / step);
  const double cells = reporter.ns("BM_PoseEstimatorUpdateStringCells");
  if (kalman > 0 && cells > 0) std::printf("Kalman update, strings as cells / as the PTM's pose: %.2f x\n", cells / kalman);
  benchmark::Shutdown();
  return disagreement < 1e-9 ? 0 : 1;
}
