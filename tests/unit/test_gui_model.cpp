// The supervision GUI's model (gui/model): the scene's transform chain
// against a hand derivation and against the controller's own depth, the
// feed's staleness, the panel's words and alarms, and the replay timeline
// against the black box it was read from.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>
#include <unistd.h>

#include "dentibot/control/canal_path.h"
#include "dentibot/firmware/blackbox/blackbox_file.h"
#include "dentibot/firmware/sim_run.h"
#include "dentibot/gui/feed_watch.h"
#include "dentibot/gui/replay_timeline.h"
#include "dentibot/gui/scene.h"
#include "dentibot/gui/supervision_status.h"
#include "dentibot/sim/canal_model.h"
#include "recorded_procedure.h"
#include "temp_dir.h"

using namespace dentibot;
using namespace dentibot::gui;
namespace telemetry = dentibot::firmware::telemetry;

namespace {

// The recordings of this test program, removed when it exits.
const test_support::TempDir& recordings() {
  static const test_support::TempDir dir("gui");
  return dir;
}

// A procedure of `seconds` in the simulator, recorded into a black box.
std::string recordProcedure(double seconds) {
  static int n = 0;
  firmware::SimBlackBox bb;
  (void)test::recordProcedure(recordings().file("run" + std::to_string(n++) + ".dbbx"), seconds, bb, "test_gui_model");
  EXPECT_TRUE(bb.opened) << bb.error;
  return bb.path;
}

}  // namespace

// By hand: at q = 0 the flange is at (190, 0, 308) mm with z_R along +x_G
// (the datasheet's zero pose); the nominal file frame is 120 mm further
// along z_R. A tooth 5 mm along z_F, unrotated, is at (315, 0, 308) mm, and
// the tip, 16 mm down z_F from {F}, is 11 mm into {P}.
TEST(GuiScene, TheChainPlacesTheToothByHand) {
  const SceneGeometry g = nominalSceneGeometry();
  ASSERT_NEAR(g.file_working_length_m, 0.016, 1e-12);
  Record r;
  r.flags = telemetry::kPoseValid;
  r.T_F_P = {0.0, 0.0, 0.005, 0.0, 0.0, 0.0};
  const ScenePose s = scenePose(g, r);
  EXPECT_NEAR((s.T_G_frames[6].t - control::Vec3(0.190, 0.0, 0.308)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.T_G_F.t - control::Vec3(0.310, 0.0, 0.308)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.T_G_P.t - control::Vec3(0.315, 0.0, 0.308)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.tip_G - control::Vec3(0.326, 0.0, 0.308)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.tip_P - control::Vec3(0.0, 0.0, 0.011)).norm(), 0.0, 1e-12);
  EXPECT_TRUE(s.tooth_known);
  // A quarter turn of the tooth about z_F: its x axis along the file's y,
  // so the file's y axis is the tooth's x.
  r.T_F_P = {0.0, 0.0, 0.005, 0.0, 0.0, control::kPi / 2};
  const ScenePose q = scenePose(g, r);
  EXPECT_NEAR((q.T_P_F.R * control::Vec3::UnitY() - control::Vec3(1.0, 0.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((q.tip_P - control::Vec3(0.0, 0.0, 0.011)).norm(), 0.0, 1e-12);
  // Without a pose estimate nothing of the tooth is placed.
  r.flags = 0;
  EXPECT_FALSE(scenePose(g, r).tooth_known);
}

// The GUI's file tip in {P}, put through the canal model, gives the depth
// the controller published, tick by tick, over a recorded procedure.
TEST(GuiScene, TheFileTipGivesTheControllersDepthOverAProcedure) {
  const std::string path = recordProcedure(9.0);
  ReplayTimeline t;
  std::string why;
  ASSERT_TRUE(loadReplayTimeline(path, t, why)) << why;
  ASSERT_TRUE(t.geometry.has_canal);
  EXPECT_STREQ(t.geometry.canal.name, "A1");
  std::size_t with_pose = 0;
  double worst = 0.0, deepest = -1.0;
  for (const Record& r : t.records) {
    const ScenePose s = scenePose(t.geometry, r);
    if (!s.tooth_known) continue;
    ++with_pose;
    worst = std::max(worst, std::fabs(control::insertionDepth(t.geometry.canal, s.tip_P) - r.depth_m));
    deepest = std::max(deepest, r.depth_m);
  }
  EXPECT_GT(with_pose, t.records.size() / 2);
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(deepest, 0.005);  // the file went in: the check covers depths inside the canal
}

TEST(GuiFeedWatch, AFeedIsStaleOnlyAfterItsBound) {
  FeedWatch w(0.1);
  EXPECT_EQ(w.state(0.0), FeedState::kNoFeed);
  EXPECT_LT(w.age(0.0), 0.0);
  w.onRecord(1.0);
  EXPECT_EQ(w.state(1.0), FeedState::kLive);
  EXPECT_EQ(w.state(1.0999), FeedState::kLive);
  EXPECT_EQ(w.state(1.1001), FeedState::kStale);
  EXPECT_NEAR(w.age(1.35), 0.35, 1e-12);
  w.onRecord(1.4);
  EXPECT_EQ(w.state(1.45), FeedState::kLive);
  // A datagram handled late does not make the feed look younger.
  w.onRecord(1.2);
  EXPECT_NEAR(w.age(1.5), 0.1, 1e-12);
  EXPECT_EQ(w.records(), 3u);
}

// The GUI asks every kCheckPeriod_s: with the default bound, a feed that
// stops is flagged within 200 ms of its last record whatever the phase of
// the checks.
TEST(GuiFeedWatch, ADefaultFeedThatStopsIsFlaggedWithin200ms) {
  for (double phase = 0.0; phase < FeedWatch::kCheckPeriod_s; phase += 0.001) {
    FeedWatch w;
    const double last = 5.0 + phase;
    for (double t = 4.0; t <= last + 1e-12; t += 0.01) w.onRecord(t);
    double flagged = -1.0;
    for (double now = 4.0; now < 7.0; now += FeedWatch::kCheckPeriod_s) {
      if (w.state(now) == FeedState::kStale) {
        flagged = now;
        break;
      }
    }
    ASSERT_GT(flagged, 0.0);
    EXPECT_LE(flagged - w.age(flagged) - last, 1e-9);  // the last record is the one sent at `last`
    EXPECT_LE(flagged - last, 0.2) << "phase " << phase;
  }
}

TEST(GuiStatus, NamesTheStateVerdictAndReasonAsTheController) {
  Record r;
  r.state = static_cast<std::uint8_t>(fsm::ProcedureState::kCleaningShaping);
  r.verdict = static_cast<std::uint8_t>(fsm::SafetyVerdict::kFreeze);
  r.reason = static_cast<std::uint8_t>(fsm::SafetyReason::kStaleArm);
  r.flags = telemetry::kPoseValid;
  const SupervisionStatus s = supervisionStatus(r);
  EXPECT_EQ(s.state, fsm::toString(fsm::ProcedureState::kCleaningShaping));
  EXPECT_EQ(s.verdict, fsm::toString(fsm::SafetyVerdict::kFreeze));
  EXPECT_EQ(s.reason, fsm::toString(fsm::SafetyReason::kStaleArm));
  ASSERT_FALSE(s.alarms.empty());
  EXPECT_EQ(s.alarms.front().level, Alarm::Level::kCritical);
  EXPECT_NE(s.alarms.front().text.find(s.reason), std::string::npos);
}

TEST(GuiStatus, WarnsFromEightyPercentOfS2AndIsCriticalAtTheLimit) {
  Record r;
  r.flags = telemetry::kPoseValid;
  r.force_limit_N = 3.9;
  r.torque_limit_Nm = 0.012;
  r.wrench_F[2] = -3.0;  // 3.0 N apical: 77 %
  EXPECT_TRUE(supervisionStatus(r).alarms.empty());
  r.wrench_F[2] = -3.2;  // 82 %
  auto s = supervisionStatus(r);
  ASSERT_EQ(s.alarms.size(), 1u);
  EXPECT_EQ(s.alarms[0].level, Alarm::Level::kWarning);
  EXPECT_NEAR(s.apical_force_N, 3.2, 1e-12);
  r.wrench_F[2] = -3.9;
  r.wrench_F[5] = -0.0125;  // torque either way counts: |M_z|
  s = supervisionStatus(r);
  ASSERT_EQ(s.alarms.size(), 2u);
  EXPECT_EQ(s.alarms[0].level, Alarm::Level::kCritical);
  EXPECT_EQ(s.alarms[1].level, Alarm::Level::kCritical);
  EXPECT_NEAR(s.axial_torque_Nm, 0.0125, 1e-12);
  // A pull on the file is not an apical force.
  r.wrench_F[2] = 5.0;
  r.wrench_F[5] = 0.0;
  EXPECT_TRUE(supervisionStatus(r).alarms.empty());
}

TEST(GuiStatus, TrackingErrorIsSplitLateralAxialRotation) {
  Record r;
  r.flags = telemetry::kPoseValid;
  r.error = {0.0003, 0.0004, -0.0002, 0.0, 0.0, control::degToRad(2.0)};
  const SupervisionStatus s = supervisionStatus(r);
  EXPECT_NEAR(s.lateral_error_mm, 0.5, 1e-12);
  EXPECT_NEAR(s.axial_error_mm, 0.2, 1e-12);
  EXPECT_NEAR(s.rotation_error_deg, 2.0, 1e-12);
}

// The timeline holds one record per tick whose state and depth are what the
// black box recorded for that tick, and finds the record of a time.
TEST(GuiReplayTimeline, HoldsEveryTickAsRecorded) {
  const std::string path = recordProcedure(3.0);
  ReplayTimeline t;
  std::string why;
  ASSERT_TRUE(loadReplayTimeline(path, t, why)) << why;
  EXPECT_TRUE(t.warning.empty()) << t.warning;
  firmware::blackbox::BlackBoxReader reader;
  ASSERT_TRUE(reader.open(path, why)) << why;
  firmware::blackbox::TickRecord tick;
  std::size_t i = 0, differ = 0;
  while (reader.next(tick)) {
    ASSERT_LT(i, t.records.size());
    const Record& r = t.records[i++];
    if (r.tick != tick.tick || r.state != tick.state || r.verdict != tick.verdict || r.depth_m != tick.depth_m) ++differ;
  }
  EXPECT_EQ(i, t.records.size());
  EXPECT_EQ(differ, 0u);
  EXPECT_NEAR(t.period_s, 0.01, 1e-12);
  EXPECT_NEAR(t.duration(), 0.01 * static_cast<double>(t.records.size() - 1), 1e-9);
  EXPECT_EQ(t.indexAt(-1.0), 0u);
  EXPECT_EQ(t.indexAt(0.0), 0u);
  EXPECT_EQ(t.indexAt(2.345), 234u);
  EXPECT_EQ(t.indexAt(1e6), t.records.size() - 1);
  EXPECT_NEAR(t.records[0].canal_length_m, t.geometry.canal.length_mm * 1e-3, 1e-15);
}

// A file cut in the middle of a record (a power loss) replays to its last
// whole tick, and says where it ends; what is not a black box is refused.
TEST(GuiReplayTimeline, ACutFileIsShownToItsLastWholeTickAndSaysSo) {
  const std::string path = recordProcedure(2.0);
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 2000u);
  const std::string cut = path + ".cut";
  {
    std::ofstream out(cut, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() - 500));
  }
  ReplayTimeline full, part;
  std::string why;
  ASSERT_TRUE(loadReplayTimeline(path, full, why)) << why;
  ASSERT_TRUE(loadReplayTimeline(cut, part, why)) << why;
  EXPECT_LT(part.records.size(), full.records.size());
  EXPECT_GE(part.records.size() + 3, full.records.size());
  {
    std::ofstream junk(path + ".junk", std::ios::binary);
    junk << "not a black box\n";
  }
  EXPECT_FALSE(loadReplayTimeline(path + ".junk", part, why));
  EXPECT_NE(why.find(".junk"), std::string::npos) << why;
}
