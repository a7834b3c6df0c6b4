// The robot's configuration: the documented examples parse, and every kind
// of mistake is named with its key and reason (unknown key with a
// suggestion, wrong type, out of range with the range, missing required
// device), all in one report.
#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <string>

#include "dentibot/firmware/robot/robot_config.h"

using dentibot::firmware::robot::ConfigProblems;
using dentibot::firmware::robot::RobotConfig;
using dentibot::firmware::robot::parseRobotConfig;

namespace {

std::string readFile(const std::string& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string sourceDir() { return DENTIBOT_SOURCE_DIR; }

bool has(const ConfigProblems& p, const std::string& text) {
  for (const auto& m : p.messages)
    if (m.find(text) != std::string::npos) return true;
  return false;
}

std::string all(const ConfigProblems& p) {
  std::string s;
  for (const auto& m : p.messages) s += m + "\n";
  return s;
}

// The bench example with one line replaced.
std::string benchWith(const std::string& from, const std::string& to) {
  std::string s = readFile(sourceDir() + "/config/bench.toml");
  const std::size_t i = s.find(from);
  EXPECT_NE(i, std::string::npos) << from;
  if (i != std::string::npos) s.replace(i, from.size(), to);
  return s;
}

struct InSourceDir {  // the canal file path in the examples is relative to the source tree
  std::string old;
  InSourceDir() {
    char buf[4096];
    old = getcwd(buf, sizeof buf) != nullptr ? buf : ".";
    EXPECT_EQ(chdir(sourceDir().c_str()), 0);
  }
  ~InSourceDir() { EXPECT_EQ(chdir(old.c_str()), 0); }
};

}  // namespace

TEST(RobotConfig, TheDocumentedExamplesParse) {
  InSourceDir here;
  for (const char* f : {"config/bench.toml", "config/plant.toml", "config/absent.toml"}) {
    RobotConfig c;
    ConfigProblems p;
    EXPECT_TRUE(dentibot::firmware::robot::loadRobotConfig(f, c, p)) << f << ":\n" << all(p);
  }
  RobotConfig c;
  ConfigProblems p;
  ASSERT_TRUE(dentibot::firmware::robot::loadRobotConfig("config/bench.toml", c, p));
  EXPECT_STREQ(c.can.interface.data(), "can0");
  EXPECT_EQ(c.ati.base_id, 0x20);
  EXPECT_EQ(c.meca.address, "192.168.0.100");
  EXPECT_EQ(c.handpiece.node_id, 1);
  EXPECT_NEAR(c.handpiece.rated_torque_nm, 0.05, 1e-12);
  EXPECT_NEAR(c.pots.channel[0].fixed_length_m, 0.04572, 1e-12);
  EXPECT_NEAR(c.pots.channel[5].metres_per_volt, 0.01151515, 1e-12);
  EXPECT_STREQ(c.canal.name, "A1");
  EXPECT_NEAR(c.controller.params.inner_period, 0.01, 1e-15);
  EXPECT_NEAR(c.controller.params.outer_period, 0.05, 1e-15);
  EXPECT_EQ(c.controller.supervisor.max_data_age_ns, 20'000'000);
  EXPECT_EQ(c.rt.priority, 80);
  EXPECT_EQ(c.operator_input.key_count, 8U);
  ASSERT_EQ(c.telemetry.size(), 1U);  // the supervision PC, every tick
  EXPECT_STREQ(c.telemetry[0].endpoint.host, "192.168.0.20");
  EXPECT_EQ(c.telemetry[0].endpoint.port, 7600);
  EXPECT_EQ(c.telemetry[0].every, 1);
}

TEST(RobotConfig, TelemetryDestinationsAtTheirRates) {
  InSourceDir here;
  RobotConfig c;
  ConfigProblems p;
  ASSERT_TRUE(parseRobotConfig(benchWith("decimated = []", "decimated = [\"127.0.0.1:7601\", \"localhost:7602\"]"),
                               "bench.toml", c, p))
      << all(p);
  ASSERT_EQ(c.telemetry.size(), 3U);
  EXPECT_EQ(c.telemetry[1].endpoint.port, 7601);
  EXPECT_EQ(c.telemetry[1].every, 10);  // decimation
  EXPECT_STREQ(c.telemetry[2].endpoint.host, "localhost");
}

TEST(RobotConfig, AMisspeltKeyAndAValueOutOfRangeAreBothNamed) {
  InSourceDir here;
  std::string text = benchWith("interface = \"can0\"", "interfce = \"can0\"");
  const std::size_t i = text.find("priority = 80");
  text.replace(i, 13, "priority = 120");
  RobotConfig c;
  ConfigProblems p;
  EXPECT_FALSE(parseRobotConfig(text, "bench.toml", c, p));
  EXPECT_TRUE(has(p, "devices.can.interfce: unknown key (did you mean interface?)")) << all(p);
  EXPECT_TRUE(has(p, "devices.can.interface: missing")) << all(p);
  EXPECT_TRUE(has(p, "rt.priority: 120 is out of range [0, 98]")) << all(p);
}

TEST(RobotConfig, EveryKindOfMistakeIsNamed) {
  InSourceDir here;
  struct Case {
    const char* from;
    const char* to;
    const char* expect;
  } cases[] = {
      {"base_id = 0x20", "base_id = \"0x20\"", "devices.ati.base_id: expected an integer, got a string"},
      {"base_id = 0x20", "base_id = 0x80", "devices.ati.base_id: 128 is out of range [0, 127]"},
      {"port = 10000", "port = 1.5", "devices.meca500.port: expected an integer, got a number"},
      {"inner_hz = 100", "inner_hz = 500", "rates.inner_hz: must be 100 or 1000"},
      {"apical_force_N = 3.9", "apical_force_N = 4.5", "limits.apical_force_N: 4.5 is out of range [0.1, 3.9]"},
      {"mode = \"identify\"", "mode = \"guess\"", "gravity.mode: \"guess\" is not one of identify | given"},
      {"stop = \"KEY_S\"", "stop = \"KEY_NOPE\"", "devices.foot_switch.stop: \"KEY_NOPE\" is not a key name"},
      {"resume = \"KEY_R\"", "resume = \"KEY_S\"", "devices.foot_switch.resume: \"KEY_S\" is bound twice"},
      {"channels = [0, 1, 2, 3, 4, 5]", "channels = [0, 1, 2]", "devices.pots.channels: expected an array of 6 numbers"},
      {"file = \"config/canals/A1.canal\"", "file = \"/dev/zero\"",
       "canal.file: /dev/zero: not a regular file of at most 1 MiB"},
      {"watchdog_priority = 90", "watchdog_priority = 70", "rt.watchdog_priority: must be above rt.priority (80)"},
      {"[devices.handpiece]", "[devices.handpeice]", "devices.handpeice: unknown key (did you mean handpiece?)"},
      {"lock_memory = true", "lock_memory = 1", "rt.lock_memory: expected true or false, got an integer"},
      {"rpdo1_cob_id = 0x230", "rpdo1_cob_id = 0x20A",
       "devices.handpiece.rpdo1_cob_id: CAN id 0x20A of the drive collides with the ATI board's ids 0x200-0x20F"},
      {"rpdo1_cob_id = 0x230", "", "devices.handpiece.rpdo1_cob_id: CAN id 0x201 of the drive collides"},
      {"apical_force_N = 3.9", "apical_force_N = nan", "limits.apical_force_N: nan is out of range"},
      {"\"192.168.0.20:7600\"", "\"supervisor.local:7600\"",
       "telemetry.destinations: element 0: \"supervisor.local:7600\": host must be a numeric IPv4 address"},
      {"\"192.168.0.20:7600\"", "7600", "telemetry.destinations: element 0: expected a string \"HOST:PORT\""},
      {"decimation = 10", "decimation = 0", "telemetry.decimation: 0 is out of range [1, 1000]"},
      {"max_tick_lateness_ms = 20", "max_tick_lateness_ms = 60",
       "limits.max_tick_lateness_ms: 60 ms must be below [devices.meca500] velocity_timeout_s (0.05 s)"},
      {"velocity_timeout_s = 0.05", "velocity_timeout_s = 0.015",
       "limits.max_tick_lateness_ms: 20 ms must be below [devices.meca500] velocity_timeout_s (0.015 s)"},
      {"reverse_prediction_horizon_ms = 35.0", "reverse_prediction_horizon_ms = 250",
       "control.reverse_prediction_horizon_ms: 250 is out of range [0, 200]"},
      {"axial_torque_mNm = 12.0", "axial_torque_mNm = 10.0",
       "limits.axial_torque_mNm: 10 mN*m is below [control] reverse_prediction_torque_mNm (11 mN*m): the file would "
       "reverse only after S2's limit"},
      {"timing_faults_tolerated = 2", "timing_faults_tolerated = -1",
       "limits.timing_faults_tolerated: -1 is out of range [0, 100]"},
      {"timing_fault_window_s = 1.0", "timing_fault_window_s = 20", "limits.timing_fault_window_s: 20 is out of range [0.01, 10]"},
      {"fracture_residual_torque_mNm = 0.4", "fracture_residual_torque_mNm = 1.6",
       "limits.fracture_residual_torque_mNm: 1.6 mN*m must be below fracture_loaded_torque_mNm (1.5 mN*m): a collapse is a "
       "fall from one to the other"},
      {"fracture_residual_push_N = 0.1", "fracture_residual_push_N = 0.5",
       "limits.fracture_residual_push_N: 0.5 N must be below fracture_loaded_push_N (0.35 N)"},
      {"fracture_loaded_ticks = 3", "fracture_loaded_ticks = 0", "limits.fracture_loaded_ticks: 0 is out of range [1, 100]"},
  };
  for (const Case& k : cases) {
    RobotConfig c;
    ConfigProblems p;
    EXPECT_FALSE(parseRobotConfig(benchWith(k.from, k.to), "bench.toml", c, p)) << k.to;
    EXPECT_TRUE(has(p, k.expect)) << k.to << " gave:\n" << all(p);
  }
  // Not TOML at all: the parser's own message with line and column.
  RobotConfig c;
  ConfigProblems p;
  EXPECT_FALSE(parseRobotConfig("[devices\ninterface = 1", "broken.toml", c, p));
  ASSERT_EQ(p.messages.size(), 1U);
  EXPECT_EQ(p.messages[0].rfind("broken.toml:1:", 0), 0U) << p.messages[0];
  // Table headers Debian's toml++ 3.3 would assert on (found by the fuzzer).
  for (const char* bad : {"[[[1]]]\n", "[`evices.can]\n", "[=\n", "x = 1\n  [[ ]]\n"}) {
    ConfigProblems h;
    EXPECT_FALSE(parseRobotConfig(bad, "bad.toml", c, h)) << bad;
    ASSERT_FALSE(h.messages.empty());
    EXPECT_NE(h.messages[0].find("malformed table header"), std::string::npos) << h.messages[0];
  }
  // Not ASCII, or a control character: refused with the line (the library
  // reaches an unreachable point on some code points).
  for (const char* bad : {"a = \"\xCA\xA2\"\n", "x = 1\ny = \"\x01\"\n"}) {
    ConfigProblems h;
    EXPECT_FALSE(parseRobotConfig(bad, "bin.toml", c, h)) << bad;
    ASSERT_FALSE(h.messages.empty());
    EXPECT_NE(h.messages[0].find("(the configuration is plain ASCII)"), std::string::npos) << h.messages[0];
  }
  // A missing device table.
  ConfigProblems q;
  EXPECT_FALSE(parseRobotConfig("[canal]\nfile = \"config/canals/A1.canal\"\n", "empty.toml", c, q));
  EXPECT_TRUE(has(q, "devices: missing")) << all(q);
}

TEST(RobotConfig, TheReverseTriggersAreRead) {
  // The bench's file: the torque threshold at 8 mN*m, the predictive
  // trigger on at 35 ms to 11 mN*m (docs/obstruction.md); then off, with
  // its torque read as 10.5 mN*m.
  InSourceDir here;
  RobotConfig c;
  ConfigProblems p;
  ASSERT_TRUE(parseRobotConfig(benchWith("reverse_torque_mNm = 8.0", "reverse_torque_mNm = 8.0"), "bench.toml", c, p))
      << all(p);
  EXPECT_DOUBLE_EQ(c.controller.procedure.torque_limit, 8e-3);
  EXPECT_DOUBLE_EQ(c.controller.procedure.torque_prediction_horizon, 0.035);
  EXPECT_DOUBLE_EQ(c.controller.procedure.torque_prediction_limit, 11e-3);
  std::string text = benchWith("reverse_prediction_horizon_ms = 35.0", "reverse_prediction_horizon_ms = 0");
  const std::size_t i = text.find("reverse_prediction_torque_mNm = 11.0");
  ASSERT_NE(i, std::string::npos);
  text.replace(i, 36, "reverse_prediction_torque_mNm = 10.5");
  ConfigProblems q;
  ASSERT_TRUE(parseRobotConfig(text, "bench.toml", c, q)) << all(q);
  EXPECT_DOUBLE_EQ(c.controller.procedure.torque_prediction_horizon, 0.0);
  EXPECT_DOUBLE_EQ(c.controller.procedure.torque_prediction_limit, 10.5e-3);
}

TEST(RobotConfig, TheFractureCheckIsRead) {
  // The bench's file holds the controller's defaults (docs/fracture.md),
  // the check on; file_fracture_check turns it off.
  InSourceDir here;
  RobotConfig c;
  ConfigProblems p;
  ASSERT_TRUE(parseRobotConfig(benchWith("fracture_loaded_ticks = 3", "fracture_loaded_ticks = 4"), "bench.toml", c, p))
      << all(p);
  const dentibot::fsm::SupervisorConfig d;
  EXPECT_TRUE(c.controller.supervisor.check_file_fracture);
  EXPECT_TRUE(d.check_file_fracture);
  EXPECT_DOUBLE_EQ(c.controller.supervisor.fracture_loaded_torque, d.fracture_loaded_torque);
  EXPECT_DOUBLE_EQ(c.controller.supervisor.fracture_loaded_push, d.fracture_loaded_push);
  EXPECT_EQ(c.controller.supervisor.fracture_loaded_ticks, 4);
  EXPECT_DOUBLE_EQ(c.controller.supervisor.fracture_residual_torque, d.fracture_residual_torque);
  EXPECT_DOUBLE_EQ(c.controller.supervisor.fracture_residual_push, d.fracture_residual_push);
  ConfigProblems q;
  ASSERT_TRUE(parseRobotConfig(benchWith("file_fracture_check = true", "file_fracture_check = false"), "bench.toml", c, q))
      << all(q);
  EXPECT_FALSE(c.controller.supervisor.check_file_fracture);
}

TEST(RobotConfig, ThePtmConsistencyCheckIsRead) {
  // The bench's file holds the controller's defaults (docs/pose-estimator.md),
  // the check on; its limit is read and bounded.
  InSourceDir here;
  RobotConfig c;
  ConfigProblems p;
  ASSERT_TRUE(parseRobotConfig(benchWith("ptm_innovation_limit = 1000", "ptm_innovation_limit = 1500"), "bench.toml", c, p))
      << all(p);
  EXPECT_TRUE(c.controller.supervisor.check_ptm_consistency);
  EXPECT_DOUBLE_EQ(c.controller.supervisor.ptm_innovation_limit, 1500.0);
  RobotConfig off;
  ConfigProblems q;
  ASSERT_TRUE(parseRobotConfig(benchWith("ptm_consistency_check = true", "ptm_consistency_check = false"), "bench.toml", off, q))
      << all(q);
  EXPECT_FALSE(off.controller.supervisor.check_ptm_consistency);
  EXPECT_DOUBLE_EQ(off.controller.supervisor.ptm_innovation_limit, dentibot::fsm::SupervisorConfig{}.ptm_innovation_limit);
  RobotConfig low;
  ConfigProblems r;
  EXPECT_FALSE(parseRobotConfig(benchWith("ptm_innovation_limit = 1000", "ptm_innovation_limit = 50"), "bench.toml", low, r));
  EXPECT_TRUE(has(r, "limits.ptm_innovation_limit: 50 is out of range [100, 1e+06]")) << all(r);
}

TEST(RobotConfig, TheLedgeCheckIsRead) {
  // The bench's file holds the controller's defaults (docs/fracture.md,
  // "Ledges"), the check on; its thresholds are read and bounded.
  InSourceDir here;
  RobotConfig c;
  ConfigProblems p;
  ASSERT_TRUE(parseRobotConfig(benchWith("ledge_ticks = 25", "ledge_ticks = 40"), "bench.toml", c, p)) << all(p);
  const dentibot::fsm::SupervisorConfig d;
  EXPECT_TRUE(c.controller.supervisor.check_ledge);
  EXPECT_DOUBLE_EQ(c.controller.supervisor.ledge_push, d.ledge_push);
  EXPECT_DOUBLE_EQ(c.controller.supervisor.ledge_torque, d.ledge_torque);
  EXPECT_EQ(c.controller.supervisor.ledge_ticks, 40);
  RobotConfig off;
  ConfigProblems q;
  ASSERT_TRUE(parseRobotConfig(benchWith("ledge_check = true", "ledge_check = false"), "bench.toml", off, q)) << all(q);
  EXPECT_FALSE(off.controller.supervisor.check_ledge);
  RobotConfig bad;
  ConfigProblems r;
  EXPECT_FALSE(parseRobotConfig(benchWith("ledge_ticks = 25", "ledge_ticks = 0"), "bench.toml", bad, r));
  EXPECT_TRUE(has(r, "limits.ledge_ticks")) << all(r);
  RobotConfig torque;
  ConfigProblems t;
  ASSERT_TRUE(parseRobotConfig(benchWith("ledge_torque_mNm = 0.3", "ledge_torque_mNm = 0.5"), "bench.toml", torque, t))
      << all(t);
  EXPECT_DOUBLE_EQ(torque.controller.supervisor.ledge_torque, 0.5e-3);  // mN*m in the file, N*m in the controller
}

TEST(RobotConfig, TheLoopsToothPoseIsChosen) {
  // The bench's file holds the controller's default, the alpha-beta tracker;
  // "estimator" puts the Kalman estimator in the loop; anything else is named.
  InSourceDir here;
  RobotConfig c;
  ConfigProblems p;
  ASSERT_TRUE(parseRobotConfig(benchWith("loop_pose = \"tracker\"", "loop_pose = \"tracker\""), "bench.toml", c, p)) << all(p);
  EXPECT_EQ(c.controller.loop_on_estimator, dentibot::firmware::ControllerConfig{}.loop_on_estimator);
  EXPECT_FALSE(c.controller.loop_on_estimator);
  RobotConfig e;
  ConfigProblems q;
  ASSERT_TRUE(parseRobotConfig(benchWith("loop_pose = \"tracker\"", "loop_pose = \"estimator\""), "bench.toml", e, q)) << all(q);
  EXPECT_TRUE(e.controller.loop_on_estimator);
  RobotConfig bad;
  ConfigProblems r;
  EXPECT_FALSE(parseRobotConfig(benchWith("loop_pose = \"tracker\"", "loop_pose = \"kalman\""), "bench.toml", bad, r));
  EXPECT_TRUE(has(r, "control.loop_pose: \"kalman\" is not one of estimator | tracker")) << all(r);
}

TEST(RobotConfig, TheEstimatorsStringMeasurementIsChosen) {
  // The bench's file holds the estimator's defaults (the strings as their
  // cells, the pots' 0.2 mm steps and 0.029 mm noise); "pose" reads the
  // PTM's solved pose; anything else, or a step out of range, is named.
  InSourceDir here;
  const dentibot::control::PatientPoseEstimatorConfig defaults;
  RobotConfig c;
  ConfigProblems p;
  ASSERT_TRUE(parseRobotConfig(benchWith("loop_pose = \"tracker\"", "loop_pose = \"tracker\""), "bench.toml", c, p)) << all(p);
  EXPECT_EQ(c.controller.pose_estimator.measurement, defaults.measurement);
  EXPECT_EQ(c.controller.pose_estimator.measurement, dentibot::control::StringMeasurement::kStringCells);
  EXPECT_DOUBLE_EQ(c.controller.pose_estimator.string_resolution, defaults.string_resolution);
  EXPECT_DOUBLE_EQ(c.controller.pose_estimator.string_noise_sigma, defaults.string_noise_sigma);
  RobotConfig e;
  ConfigProblems q;
  ASSERT_TRUE(parseRobotConfig(benchWith("string_measurement = \"cells\"\nstring_resolution_mm = 0.2",
                                         "string_measurement = \"pose\"\nstring_resolution_mm = 0.1"),
                               "bench.toml", e, q))
      << all(q);
  EXPECT_EQ(e.controller.pose_estimator.measurement, dentibot::control::StringMeasurement::kPtmPose);
  EXPECT_DOUBLE_EQ(e.controller.pose_estimator.string_resolution, 0.1e-3);
  RobotConfig bad;
  ConfigProblems r;
  EXPECT_FALSE(parseRobotConfig(benchWith("string_measurement = \"cells\"", "string_measurement = \"strings\""),
                                "bench.toml", bad, r));
  EXPECT_TRUE(has(r, "control.string_measurement: \"strings\" is not one of pose | cells")) << all(r);
  RobotConfig far;
  ConfigProblems f;
  EXPECT_FALSE(parseRobotConfig(benchWith("string_resolution_mm = 0.2", "string_resolution_mm = 5"), "bench.toml", far, f));
  EXPECT_TRUE(has(f, "control.string_resolution_mm")) << all(f);
}

TEST(RobotConfig, TheFreezeYieldIsReadAndBounded) {
  // The bench's file holds the controller's defaults (docs/freeze-yield.md).
  InSourceDir here;
  RobotConfig c;
  ConfigProblems p;
  ASSERT_TRUE(parseRobotConfig(benchWith("freeze_yield_gain_mm_s_per_N = 2.4", "freeze_yield_gain_mm_s_per_N = 1.5"),
                               "bench.toml", c, p))
      << all(p);
  const dentibot::control::FreezeYieldConfig defaults;
  EXPECT_TRUE(c.controller.freeze_yield.enabled);
  EXPECT_DOUBLE_EQ(c.controller.freeze_yield.gain, 1.5e-3);
  EXPECT_DOUBLE_EQ(c.controller.freeze_yield.force_threshold, defaults.force_threshold);
  EXPECT_DOUBLE_EQ(c.controller.freeze_yield.max_speed, defaults.max_speed);
  RobotConfig off;
  ConfigProblems q;
  ASSERT_TRUE(parseRobotConfig(benchWith("freeze_yield = true", "freeze_yield = false"), "bench.toml", off, q)) << all(q);
  EXPECT_FALSE(off.controller.freeze_yield.enabled);
  RobotConfig fast;
  ConfigProblems r;
  EXPECT_FALSE(parseRobotConfig(benchWith("freeze_yield_gain_mm_s_per_N = 2.4", "freeze_yield_gain_mm_s_per_N = 6"),
                                "bench.toml", fast, r));
  EXPECT_TRUE(has(r, "limits.freeze_yield_gain_mm_s_per_N: 6 is out of range [0.1, 4.8]")) << all(r);
  RobotConfig late;
  ConfigProblems s;
  EXPECT_FALSE(parseRobotConfig(benchWith("freeze_yield_force_N = 1.0", "freeze_yield_force_N = 3.0"), "bench.toml", late, s));
  EXPECT_TRUE(has(s, "limits.freeze_yield_force_N: 3 N must be below the supervisor's HRC margin (3 N): the yield must act before S2"))
      << all(s);
}

TEST(RobotConfig, TheTimingPolicyIsReadAndItsWindowBoundedInTicks) {
  InSourceDir here;
  RobotConfig c;
  ConfigProblems p;
  ASSERT_TRUE(parseRobotConfig(benchWith("timing_faults_tolerated = 2", "timing_faults_tolerated = 0"), "bench.toml", c, p))
      << all(p);
  EXPECT_EQ(c.controller.supervisor.max_timing_faults_in_window, 0);
  EXPECT_EQ(c.controller.supervisor.max_tick_lateness_ns, 20'000'000);
  EXPECT_DOUBLE_EQ(c.controller.supervisor.timing_fault_window_s, 1.0);
  EXPECT_EQ(c.controller.supervisor.max_data_age_ns, 20'000'000);  // two ticks unless given
  ASSERT_TRUE(parseRobotConfig(benchWith("timing_faults_tolerated = 2", "max_data_age_ms = 45"), "bench.toml", c, p)) << all(p);
  EXPECT_EQ(c.controller.supervisor.max_data_age_ns, 45'000'000);
  ConfigProblems r;
  EXPECT_FALSE(parseRobotConfig(benchWith("timing_faults_tolerated = 2", "max_data_age_ms = 15"), "bench.toml", c, r));
  EXPECT_TRUE(has(r, "limits.max_data_age_ms: 15 ms is less than two ticks (20 ms at 100 Hz)")) << all(r);
  std::string text = benchWith("timing_fault_window_s = 1.0", "timing_fault_window_s = 2.0");
  text.replace(text.find("inner_hz = 100"), 14, "inner_hz = 1000");
  ConfigProblems q;
  EXPECT_FALSE(parseRobotConfig(text, "bench.toml", c, q));
  EXPECT_TRUE(has(q, "rates.inner_hz: with [limits] timing_fault_window_s = 2 s the window is 2000 ticks; at most 1000"))
      << all(q);
}

TEST(RobotConfig, AFileThatIsNotARegularFileIsRefused) {
  RobotConfig c;
  ConfigProblems p;
  EXPECT_FALSE(dentibot::firmware::robot::loadRobotConfig("/dev/zero", c, p));
  EXPECT_TRUE(has(p, "/dev/zero: not a regular file")) << all(p);
  ConfigProblems q;
  EXPECT_FALSE(dentibot::firmware::robot::loadRobotConfig("/nonexistent.toml", c, q));
  EXPECT_TRUE(has(q, "/nonexistent.toml: No such file or directory")) << all(q);
}
