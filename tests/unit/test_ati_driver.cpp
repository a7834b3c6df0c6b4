// The ATI driver against the simulated NETCANOEM board over the simulated
// CAN link: configuration from the board's own answers, a known wrench back
// within one gauge count, the status word and lost frames handled.
#include <gtest/gtest.h>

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
