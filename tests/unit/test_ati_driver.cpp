// The ATI driver against the simulated NETCANOEM board over the simulated
// CAN link: configuration from the board's own answers, a known wrench back
// within one gauge count, the status word and lost frames handled.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dentibot/drivers/ati_netcan_driver.h"
#include "dentibot/sim/ati_board.h"
#include "dentibot/sim/sim_can.h"
#include "manual_clock.h"

using namespace dentibot;

namespace {
using test_support::ManualClock;

struct Rig {
  ManualClock clock;
  sim::SimCanLink link{clock};
  sim::AtiBoard board{link.deviceSide(), sim::AtiBoardConfig{}};
  drivers::AtiNetCanDriver driver{link.hostSide(), clock, drivers::AtiDriverConfig{}};
  // One 10 ms tick: request, the board answers, the driver reads.
  bool tick(hal::WrenchSample& s) {
    driver.requestSample();
    board.process();
    clock.t += 10'000'000;
    return driver.read(s);
  }
};
}  // namespace

TEST(AtiDriver, ConfiguresFromTheBoardAndReadsAKnownWrench) {
  Rig rig;
  const control::Wrench w{control::Vec3(0.35, -1.2, 3.9), control::Vec3(0.012, -0.004, 0.0021)};
  rig.board.setTrueWrench(w);
  hal::WrenchSample s;
  bool got = false;
  for (int k = 0; k < 20 && !got; ++k) got = rig.tick(s);
  ASSERT_TRUE(got);
  EXPECT_EQ(rig.driver.state(), drivers::AtiNetCanDriver::State::kRun);
  EXPECT_EQ(rig.driver.reinits(), 0u);
  // The matrix came over the bus as float32: identical to the board's.
  EXPECT_EQ(rig.driver.calibration().matrix, rig.board.calibration().matrix);
  // Rounding to whole gauge counts: each axis within the sum of |C row| / 2
  // counts, i.e. about one count's worth (0.002 N, 3e-5 N*m) times the row norm.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(s.force_S[static_cast<std::size_t>(i)], w.f[i], 0.004) << i;
    EXPECT_NEAR(s.torque_S[static_cast<std::size_t>(i)], w.tau[i], 6e-5) << i;
  }
  EXPECT_TRUE(s.health.ok());
}

TEST(AtiDriver, StatusWordErrorMarksTheSampleUnusable) {
  Rig rig;
  hal::WrenchSample s;
  for (int k = 0; k < 20; ++k) rig.tick(s);
  rig.board.setStatusWord(0x8000 | 0x0010);  // any error + supply high
  EXPECT_FALSE(rig.tick(s));
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kDeviceError);
  EXPECT_EQ(s.status_word, 0x8010);
}

TEST(AtiDriver, LostFramesEscalateToReinitAndRecover) {
  Rig rig;
  hal::WrenchSample s;
  for (int k = 0; k < 20; ++k) rig.tick(s);
  ASSERT_EQ(rig.driver.state(), drivers::AtiNetCanDriver::State::kRun);
  rig.link.setDropToHost(true);
  for (int k = 0; k < 10; ++k) EXPECT_FALSE(rig.tick(s));
  EXPECT_GE(rig.driver.reinits(), 1u);
  rig.link.setDropToHost(false);
  bool got = false;
  for (int k = 0; k < 20 && !got; ++k) got = rig.tick(s);
  EXPECT_TRUE(got);
}

TEST(AtiDriver, SaturatedGaugeIsInvalid) {
  Rig rig;
  hal::WrenchSample s;
  for (int k = 0; k < 20; ++k) rig.tick(s);
  rig.board.setTrueWrench(control::Wrench{control::Vec3(0, 0, 500.0), control::Vec3::Zero()});  // far beyond range
  EXPECT_FALSE(rig.tick(s));
  EXPECT_TRUE(s.saturated);
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kInvalid);
}

TEST(AtiDriver, ACalibrationThatCannotBeRightNeverGivesASample) {
  struct Case {
    const char* what;
    void (*corrupt)(sim::AtiBoard&);
    const char* problem;
  } cases[] = {
      {"NaN row", [](sim::AtiBoard& b) { b.setReportedRow(2, std::nanf("")); }, "not finite"},
      {"zero row", [](sim::AtiBoard& b) { b.setReportedRow(4, 0.0f); }, "all zero"},
      {"counts per unit 0", [](sim::AtiBoard& b) { b.setReportedCountsPerUnit(0, 1000000); }, "counts per unit"},
      {"counts per unit absurd", [](sim::AtiBoard& b) { b.setReportedCountsPerUnit(4000000000U, 1000000); }, "counts per unit"},
      // A scale 1000 times too small: 32767 counts would be 0.07 N full scale.
      {"wrong scale", [](sim::AtiBoard& b) { b.setReportedCountsPerUnit(1000000000U, 1000000); }, "full scale"},
  };
  for (const Case& c : cases) {
    Rig rig;
    c.corrupt(rig.board);
    hal::WrenchSample s;
    bool got = false;
    for (int k = 0; k < 100; ++k) got = rig.tick(s) || got;
    EXPECT_FALSE(got) << c.what;
    EXPECT_NE(rig.driver.state(), drivers::AtiNetCanDriver::State::kRun) << c.what;
    EXPECT_GE(rig.driver.reinits(), 1u) << c.what;
    EXPECT_NE(std::string(rig.driver.lastProblem()).find(c.problem), std::string::npos) << c.what << ": " << rig.driver.lastProblem();
  }
}

TEST(AtiDriver, ExtendedAndRemoteFramesAreNoAnswer) {
  Rig rig;
  hal::WrenchSample s;
  for (int k = 0; k < 20; ++k) rig.tick(s);
  ASSERT_EQ(rig.driver.state(), drivers::AtiNetCanDriver::State::kRun);
  (void)rig.driver.read(s);
  const std::uint32_t before = s.health.sequence;
  // A gauge pair with the right ids but the EFF or the RTR flag set.
  for (std::uint32_t flag : {hal::CanFrame::kEffFlag, hal::CanFrame::kRtrFlag}) {
    hal::CanFrame a, b;
    a.id = drivers::ati::frameId(drivers::ati::kDefaultBaseId, 0x0) | flag;
    a.len = 8;
    b.id = drivers::ati::frameId(drivers::ati::kDefaultBaseId, 0x1) | flag;
    b.len = 6;
    rig.link.deviceSide().send(a);
    rig.link.deviceSide().send(b);
  }
  EXPECT_FALSE(rig.driver.read(s));
  EXPECT_EQ(s.health.sequence, before);
  EXPECT_GE(s.health.error_count, 4u);
}
