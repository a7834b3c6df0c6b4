// Zero heap allocations in the control functions: the global operator new
// and malloc-family entry points of this test binary count calls; every
// control function runs 10^4 times and the count must not move. Eigen's own
// guard (EIGEN_RUNTIME_NO_MALLOC, active with assertions on) is armed too.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "dentibot/control/file_flexibility.h"
#include "dentibot/control/gravity_compensation.h"
#include "dentibot/control/hybrid_controller.h"
#include "dentibot/control/meca500_kinematics.h"
#include "dentibot/control/ptm.h"
#include "dentibot/control/tcp_calibration.h"
#include "dentibot/control/twist_mapping.h"
#include "dentibot/firmware/sim_run.h"
#include "heap_counter.h"
#ifdef DENTIBOT_HAVE_EXPERIMENTS
#include "experiments.h"
#endif
#include "temp_dir.h"


using namespace dentibot::control;

namespace {

// 10^4 calls of each function; DENTIBOT_NO_ALLOCATION_CALLS lowers it for
// the emulated target runs (qemu-user), where each call costs 20-40 times
// more and the first calls already take every path that could allocate.
int callCount() {
  const char* v = std::getenv("DENTIBOT_NO_ALLOCATION_CALLS");
  const int n = v != nullptr ? std::atoi(v) : 0;
  return n > 0 && n < 10000 ? n : 10000;
}

template <typename F>
long allocationsDuring(F&& f) {
  const int calls = callCount();
  Eigen::internal::set_is_malloc_allowed(false);
  const long before = dentibot::tools::heapAllocations();
  for (int i = 0; i < calls; ++i) f(i);
  const long after = dentibot::tools::heapAllocations();
  Eigen::internal::set_is_malloc_allowed(true);
  return after - before;
}

volatile double g_sink = 0.0;  // keeps the optimiser from removing the calls

}  // namespace

TEST(NoAllocation, CounterSeesAnAllocation) {
  // The counter itself works: a std::vector growth is counted.
  const long before = dentibot::tools::heapAllocations();
  std::vector<int> v(100);
  g_sink = v[0];
  EXPECT_GT(dentibot::tools::heapAllocations(), before);
}

TEST(NoAllocation, ArmKinematicsAndTwistMapping) {
  const ArmModel arm = meca500R3Nominal();
  const Transform T_R_F = Transform::fromParts(Mat3::Identity(), Vec3(0, 0, 0.1));
  EXPECT_EQ(allocationsDuring([&](int i) {
              JointVector q = JointVector::Constant(1e-4 * i);
              const ArmKinematicsState s = forwardKinematicsWithJacobian(arm, q);
              const Twist t = flangeTwistFromFileTwist(Twist{Vec3(0.001, 0, 0), Vec3(0, 0.01, 0)}, s.T_G_R, T_R_F);
              const JointVelocitySolution sol = dampedInverse(s.J_G_R, t, DampedInverseConfig{});
              g_sink = g_sink + sol.qdot[0] + forwardKinematics(arm, q).t.x() + flangeJacobian(arm, q)(0, 0);
            }),
            0);
}

TEST(NoAllocation, PtmSolver) {
  const PtmGeometry g = ptmPublishedGeometry();
  const PtmSolver s(g, PtmSolver::strokeAt(g, ptmNominalPose(), kPtmHalfStroke), PtmSolverConfig{});
  const PoseVector guess = poseFromTransform(ptmNominalPose());
  EXPECT_EQ(allocationsDuring([&](int i) {
              Transform T = ptmNominalPose();
              T.t.x() += 1e-7 * i;
              const PtmSolution sol = s.forwardKinematics(s.inverseKinematics(T), guess);
              g_sink = g_sink + sol.pose.x();
            }),
            0);
}

TEST(NoAllocation, CalibrationAndWrenchProcessing) {
  std::array<Transform, 5> poses;
  for (std::size_t j = 0; j < poses.size(); ++j) {
    const Mat3 R = rotationFromEuler(0.2 * j, -0.1 * j, 0.3 * j);
    poses[j] = Transform::fromParts(R, Vec3(0.2, 0, 0.1) - R * Vec3(0, 0, 0.14));
  }
  std::array<GravitySample, 6> samples;
  for (std::size_t j = 0; j < samples.size(); ++j) {
    const Mat3 R = rotationFromEuler(0.4 * j, -0.3 * j, 0.7 * j);
    const Vec3 gS = R.transpose() * Vec3(0, 0, -3.9);
    samples[j] = GravitySample{R, Wrench{gS, Vec3(0, 0, 0.04).cross(gS)}};
  }
  const FileFlexibilityParams flex;
  EXPECT_EQ(allocationsDuring([&](int i) {
              const PivotCalibrationResult r = calibrateTipPoint(poses, PivotCalibrationConfig{});
              const GravityIdentification id = identifyGravity(samples, Mat3::Identity());
              const Wrench c = compensateGravity(id.params, samples[0].raw_S, samples[0].R_G_R);
              const Wrench wF = wrenchToFrame(c, Transform::fromParts(Mat3::Identity(), Vec3(0, 0, -0.05)));
              const FileDeflection d = fileDeflection(flex, Wrench{Vec3(0.1 + 1e-6 * i, 0, 0), Vec3(0, 0.001, 0)});
              g_sink = g_sink + r.t_R_tip.x() + wF.f.x() + d.delta_x;
            }),
            0);
}

TEST(NoAllocation, HybridControllerAllSchemes) {
  const ControlParameters p = ControlParameters::published();
  HybridState s;
  InnerLoopInputs in;
  in.T_F_P = Transform::fromParts(rotX(0.01), Vec3(0.001, 0, 0.02));
  in.T_F_P_desired = Transform::fromParts(Mat3::Identity(), Vec3(0, 0, 0.02));
  EXPECT_EQ(allocationsDuring([&](int i) {
              const auto scheme = static_cast<ControlScheme>(i % 3);
              if (i % 5 == 0) {
                outerLoopStep(p, scheme, OuterLoopInputs{Wrench{Vec3(0.1, 0, -0.3), Vec3(0, 0.0016, 0)}, Vec6::Zero()},
                              s);
              }
              const Twist t = innerLoopStep(p, scheme, in, s);
              g_sink = g_sink + t.v.x();
            }),
            0);
}

TEST(NoAllocation, WholeSimulatedRunThroughTheExecutive) {
  // Controller, executive, HAL devices, plant: 10 simulated seconds, no files.
  dentibot::firmware::SimRunConfig cfg;
  cfg.duration = 10.0;
  const long before = dentibot::tools::heapAllocations();
  const auto r = dentibot::firmware::runSimulation(cfg);
  EXPECT_EQ(dentibot::tools::heapAllocations() - before, 0);
  EXPECT_EQ(r.ticks, 1000u);
}

TEST(NoAllocation, RecordingTheBlackBoxAllocatesNothingPerTick) {
  // The black box's ring, writer thread and header are made at start-up;
  // a run twice as long must not allocate once more.
  auto allocationsOf = [](double seconds, const char* name) {
    dentibot::firmware::SimRunConfig cfg;
    cfg.procedure = true;
    cfg.duration = seconds;
    cfg.canal = dentibot::sim::findCanalModel("A1");
    cfg.insertion_depth = -1e-3;
    const dentibot::test_support::TempDir dir("noalloc");
    EXPECT_FALSE(dir.path().empty());
    dentibot::firmware::SimBlackBox bb;
    bb.path = dir.file(name);
    bb.producer = "test_no_allocation";
    cfg.black_box = &bb;
    const long before = dentibot::tools::heapAllocations();
    const auto r = dentibot::firmware::runSimulation(cfg);
    const long n = dentibot::tools::heapAllocations() - before;
    EXPECT_TRUE(bb.opened) << bb.error;
    EXPECT_EQ(bb.written, r.ticks);
    return n;
  };
  const long short_run = allocationsOf(5.0, "short.dbbx");
  const long long_run = allocationsOf(10.0, "long.dbbx");
  EXPECT_GT(short_run, 0);  // the start-up's: counted, so the comparison means something
  EXPECT_EQ(long_run, short_run);
}

TEST(NoAllocation, SimulatedProcedureWithTheStateMachine) {
  // The procedure path too: state machine, supervisor, handpiece, dentist,
  // a canal with the cutting model.
  dentibot::firmware::SimRunConfig cfg;
  cfg.procedure = true;
  cfg.duration = 10.0;
  cfg.canal = dentibot::sim::findCanalModel("A1");
  cfg.file_size = dentibot::sim::findFileSize("F3");
  cfg.insertion_depth = -1e-3;
  const long before = dentibot::tools::heapAllocations();
  const auto r = dentibot::firmware::runSimulation(cfg);
  EXPECT_EQ(dentibot::tools::heapAllocations() - before, 0);
  EXPECT_GE(r.timeline_count, 2);  // it started and met the canal
}

// The thread's own count (the soak's runs share the process): an
// allocation in another thread moves the process's count, not this one's.
TEST(NoAllocation, TheThreadsCountIsItsOwn) {
  const long mine = dentibot::tools::threadHeapAllocations();
  const long all = dentibot::tools::heapAllocations();
  std::thread t([] {
    std::vector<int> v(100);
    g_sink = v[0];
  });
  t.join();
  EXPECT_EQ(dentibot::tools::threadHeapAllocations(), mine + 1);  // the thread's own state, made by this thread
  EXPECT_GE(dentibot::tools::heapAllocations(), all + 2);
}

#ifdef DENTIBOT_HAVE_EXPERIMENTS
// The soak with the counter: nothing allocated from the first tick to the
// last, hour by hour of the continuous run and in every treatment; and an
// allocation inside the loop is seen (an observer of its own that
// allocates on every tick).
TEST(NoAllocation, TheSoakAllocatesNothingAfterStartUp) {
  dentibot::experiments::SoakOptions o;
  o.hours = 0.01;
  o.threads = 1;
  o.thread_heap_allocations = &dentibot::tools::threadHeapAllocations;
  const dentibot::experiments::SoakResult s = dentibot::experiments::runSoak(o, nullptr);
  EXPECT_TRUE(s.heap_counted);
  ASSERT_EQ(s.hours.size(), 1u);
  EXPECT_EQ(s.hours[0].heap_allocations, 0);
  ASSERT_FALSE(s.procedures.empty());
  for (const auto& p : s.procedures) EXPECT_EQ(p.span.heap_allocations, 0) << p.index;

  struct Allocating final : dentibot::firmware::SimRunObserver {
    long before = 0, after = 0;
    std::uint64_t ticks = 0;
    void started() override { before = dentibot::tools::threadHeapAllocations(); }
    void task(dentibot::firmware::TaskId, std::int64_t) override {}
    void tick(const dentibot::firmware::ControllerRecord&, const Vec6&) override {
      ++ticks;
      std::vector<int> v(3);
      g_sink = v[0];
    }
    void finished() override { after = dentibot::tools::threadHeapAllocations(); }
  } allocating;
  dentibot::firmware::SimRunConfig c;
  c.duration = 0.5;
  c.observer = &allocating;
  dentibot::firmware::runSimulation(c);
  EXPECT_EQ(allocating.ticks, 50u);
  EXPECT_EQ(allocating.after - allocating.before, 50);
}
#endif
