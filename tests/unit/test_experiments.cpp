// dentibot-experiments' library: the alignment CSV has the agreed columns
// and one row per scheme and speed; with ideal pots the PTM accuracy runs
// recover the true pose.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dentibot/firmware/sim_fault_injector.h"
#include "dentibot/firmware/sim_metrics.h"
#include "experiments.h"
#include "temp_dir.h"

using namespace dentibot;
using namespace dentibot::experiments;

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(s);
  while (std::getline(in, cell, sep)) out.push_back(cell);
  return out;
}
}  // namespace

TEST(Experiments, AlignmentCsvHasOneRowPerSchemeAndSpeedWithTheAgreedColumns) {
  AlignmentOptions o;
  o.duration = 1.0;
  const test_support::TempDir traces("experiments");
  o.trace_dir = traces.path();
  const std::vector<ClosedLoopRun> runs = runAlignment(o, nullptr);
  ASSERT_EQ(runs.size(), 9u);
  // As published, the file sits in the acrylic canal model.
  for (const ClosedLoopRun& r : runs) EXPECT_STREQ(r.config.canal->name, "A1");
  // The trace names the trajectory columns the plots read, and the patient
  // moves while its start is zero.
  {
    std::ifstream trace(runs[8].trace_path);
    std::string header, first, last, line;
    std::getline(trace, header);
    std::getline(trace, first);
    while (std::getline(trace, line)) last = line;
    const std::vector<std::string> h = split(header, ',');
    ASSERT_GE(h.size(), static_cast<std::size_t>(firmware::kTraceFileDisplacementColumn + 2));
    EXPECT_EQ(h[firmware::kTraceToothDisplacementColumn - 1], "tooth_dx_mm");
    EXPECT_EQ(h[firmware::kTraceFileDisplacementColumn - 1], "file_dx_mm");
    EXPECT_EQ(h[firmware::kTraceFileDisplacementColumn + 1], "file_dz_mm");
    const std::vector<std::string> f = split(first, ','), l = split(last, ',');
    double start = 0.0, moved = 0.0;
    for (int i = 0; i < 3; ++i) {
      start += std::fabs(std::stod(f[static_cast<std::size_t>(firmware::kTraceToothDisplacementColumn - 1 + i)]));
      const double d = std::stod(l[static_cast<std::size_t>(firmware::kTraceToothDisplacementColumn - 1 + i)]);
      moved += d * d;
    }
    EXPECT_LT(start, 0.05);               // mm: at most a tick of motion in the first row
    EXPECT_GT(std::sqrt(moved), 1.0);     // mm: 1 s at 2.5 mm/s
  }
  std::ostringstream csv;
  writeAlignmentCsv(csv, runs);
  const std::vector<std::string> lines = split(csv.str(), '\n');
  ASSERT_EQ(lines.size(), 10u);
  const std::vector<std::string> want = {"scheme",    "speed_mm_s", "e_x_mm",    "e_y_mm",    "e_z_mm",
                                         "e_phi_deg", "e_psi_deg",  "e_theta_deg", "f_x_N",   "f_y_N",
                                         "f_z_N",     "tau_x_mNm",  "tau_y_mNm", "tau_z_mNm"};
  const std::vector<std::string> header = split(lines[0], ',');
  ASSERT_GE(header.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(header[i], want[i]);
  const char* schemes[] = {"a", "b", "c"};
  const char* speeds[] = {"1.5", "2.0", "2.5"};
  for (std::size_t k = 0; k < 9; ++k) {
    const std::vector<std::string> row = split(lines[k + 1], ',');
    ASSERT_EQ(row.size(), header.size()) << lines[k + 1];
    EXPECT_EQ(row[0], schemes[k / 3]);
    EXPECT_EQ(row[1], speeds[k % 3]);
    // The errors are the run's own: x, y, z RMS combine to the total.
    double sum2 = 0;
    for (int i = 2; i < 5; ++i) sum2 += std::stod(row[static_cast<std::size_t>(i)]) * std::stod(row[static_cast<std::size_t>(i)]);
    EXPECT_NEAR(std::sqrt(sum2), runs[k].result.rms_translation_error * 1e3, 1e-3);
  }
}

TEST(Experiments, IdealPotsGiveThePtmTruthOnEveryMotion) {
  PtmAccuracyOptions o;
  o.sensors = firmware::SensorRealism::kIdeal;
  const std::vector<PtmAccuracyRow> rows = runPtmAccuracy(o, nullptr);
  ASSERT_EQ(rows.size(), 8u);
  for (const PtmAccuracyRow& r : rows) {
    EXPECT_EQ(r.failures, 0) << r.motion;
    EXPECT_GT(r.samples, 1000) << r.motion;
    // 24-bit ADC over the 38 mm stroke: 2.3 nm per count.
    EXPECT_LT(r.max_position_error_mm, 1e-3) << r.motion;
    EXPECT_LT(r.max_orientation_error_deg, 1e-2) << r.motion;
  }
  o.sensors = firmware::SensorRealism::kRealistic;
  const std::vector<PtmAccuracyRow> real = runPtmAccuracy(o, nullptr);
  for (const PtmAccuracyRow& r : real) {
    EXPECT_GT(r.mean_position_error_mm, 0.05) << r.motion;
    // The quaternion distance, from the quaternions, is half the geodesic
    // angle, from the rotation vector, sample by sample.
    EXPECT_GT(r.mean_orientation_error_deg, 1e-3) << r.motion;
    EXPECT_NEAR(2.0 * r.mean_quaternion_distance_deg, r.mean_orientation_error_deg, 1e-6) << r.motion;
    EXPECT_NEAR(2.0 * r.max_quaternion_distance_deg, r.max_orientation_error_deg, 1e-6) << r.motion;
  }
}

TEST(Experiments, PreclinicalCsvHasOneRowPerModelWithTheAgreedColumns) {
  PreclinicalOptions o;
  o.max_duration = 2.0;  // the columns, not the outcome
  const std::vector<PreclinicalRow> rows = runPreclinical(o, nullptr);
  ASSERT_EQ(rows.size(), 10u);
  std::ostringstream csv;
  writePreclinicalCsv(csv, rows);
  const std::vector<std::string> lines = split(csv.str(), '\n');
  ASSERT_EQ(lines.size(), 11u);
  const std::vector<std::string> want = {"model", "success", "volume_before_mm3", "volume_after_mm3",
                                         "enlargement_ratio", "length_before_mm", "length_after_mm", "duration_s",
                                         "max_apical_force_N", "max_axial_torque_mNm", "reverse_events"};
  const std::vector<std::string> header = split(lines[0], ',');
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(header[i], want[i]);
  EXPECT_EQ(split(lines[1], ',')[0], "A1");
  EXPECT_EQ(split(lines[10], ',')[0], "B5");
  for (const PreclinicalRow& r : rows) {
    EXPECT_FALSE(r.success) << r.model;  // 2 s is too short to reach any apex
    EXPECT_EQ(r.file_count, r.model[0] == 'A' ? 3 : 6);
    EXPECT_GT(r.run.result.canal_volume_before, 0.0);
    EXPECT_GE(r.run.result.canal_volume_after, r.run.result.canal_volume_before);
  }
}

// The executive's timing policy in closed loop, one stall of each kind in
// free air at 3 s: a single tick 15 ms late is tolerated (and nothing else
// notices it); a longer stall freezes on the next tick (the inputs are
// older than their 2-tick data age, or the tick is over the 20 ms lateness
// bound); a persistent stall, 15 ms or 5 ms every tick, freezes on the
// supervisor's count at its third tick, whatever its size.
TEST(Experiments, ExecutiveStallsAreToleratedOnlyOnceAndWithinTheBound) {
  for (int ch = 0; ch < 6; ++ch) {
    firmware::SimRunConfig c;
    c.scheme = control::ControlScheme::kHybrid;
    c.k_f = 0.0;
    c.duration = 5.0;
    c.fault = {firmware::FaultClass::kExecutiveOverrun, 3.0, ch};
    const firmware::SimRunResult r = firmware::runSimulation(c);
    const firmware::TaskStall st = firmware::executiveOverrunStall(ch);
    if (ch == 0) {
      EXPECT_EQ(st.ticks, 1);
      EXPECT_LT(r.first_non_ok, 0) << firmware::toString(r.first_non_ok_reason);
      EXPECT_EQ(r.verdict, firmware::Verdict::kOk);
      continue;
    }
    ASSERT_GE(r.freeze_time, 3.0) << ch;
    if (st.ticks == 1) {
      // The stall ends st.ns after 3.00 s; the next tick freezes.
      EXPECT_LE(r.freeze_time, 3.0 + 1e-9 * static_cast<double>(st.ns) + 0.0101) << ch;
    } else {
      EXPECT_EQ(r.first_non_ok_reason, fsm::SafetyReason::kTimingFault) << ch;
      // Three stalled ticks, then the one that freezes.
      EXPECT_LE(r.freeze_time, 3.0 + 3 * (0.01 + 1e-9 * static_cast<double>(st.ns)) + 0.0101) << ch;
    }
  }
}

TEST(Experiments, DeviceFaultsAreDetectedWithinAFewTicks) {
  // One fault of each class (the campaign cycles through them).
  FaultCampaignOptions o;
  o.count = firmware::kFaultClassCount - 1;
  const std::vector<FaultRow> rows = runFaultCampaign(o, nullptr);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(o.count));
  for (const FaultRow& f : rows) {
    // Not for the patient jerk: a FREEZE holds the arm while the jaw goes on,
    // and in the narrow A1 the jerk then drags the file against the wall
    // beyond S2 (docs/experiments/faults.md counts them).
    // Nor for an obstruction ramp past the fastest the default Reverse is
    // sure to stop below S2 whatever the cutting torque does beside it: the
    // torque threshold's 0.121 mN*m per ms (docs/obstruction.md; the
    // predictive trigger's 0.23 holds only while the cutting torque does not
    // fall).
    const bool beyond_bound =
        f.fault == firmware::FaultClass::kCanalObstruction && firmware::obstructionRamp(f.channel) > 0.121;
    if (f.fault != firmware::FaultClass::kPatientJerk && !beyond_bound) {
      EXPECT_FALSE(f.s2_violated) << firmware::toString(f.fault);
    }
    switch (f.fault) {
      case firmware::FaultClass::kPotOpen:
      case firmware::FaultClass::kPotSpike:
      case firmware::FaultClass::kArmErrorReply:
      case firmware::FaultClass::kArmDisconnect:
      case firmware::FaultClass::kArmStall:
      case firmware::FaultClass::kAtiBusDrop:
      case firmware::FaultClass::kAtiStatusError:
      case firmware::FaultClass::kArmNanRecord:
        EXPECT_TRUE(f.detected) << firmware::toString(f.fault);
        EXPECT_LE(f.latency_ticks, 5) << firmware::toString(f.fault);
        EXPECT_NE(f.final_verdict, "ok") << firmware::toString(f.fault);
        break;
      case firmware::FaultClass::kExecutiveOverrun:
        if (const firmware::TaskStall st = firmware::executiveOverrunStall(f.channel); st.ticks == 1 && st.ns <= 15'000'000) {
          // One tick 15 ms late: tolerated (docs/timing-faults.md), and harmless.
          EXPECT_FALSE(f.detected) << f.channel << " " << f.reason;
          EXPECT_EQ(f.final_verdict, "ok") << f.channel;
        } else {
          EXPECT_TRUE(f.detected) << f.channel;
          EXPECT_LE(f.latency_ticks, 5) << f.channel;
          EXPECT_NE(f.final_verdict, "ok") << f.channel;
        }
        break;
      case firmware::FaultClass::kCanalObstruction:
        // Answered by the state machine's Reverse once the torque passes 8 mN*m.
        EXPECT_TRUE(f.detected) << f.reason;
        // Its own torque when the file let go is its ramp over that time,
        // and the peak holds it and the torque the file met it on.
        ASSERT_GT(f.obstruction_released_after, 0.0);
        EXPECT_NEAR(f.obstruction_torque_at_release, firmware::obstructionRamp(f.channel) * f.obstruction_released_after,
                    0.0015 * firmware::obstructionRamp(f.channel));
        EXPECT_GE(f.peak_torque + 1e-6, f.obstruction_torque_at_release);
        EXPECT_GE(f.obstruction_base_torque, 0.0);
        break;
      case firmware::FaultClass::kFileFracture:
        EXPECT_TRUE(f.detected) << f.reason;
        EXPECT_EQ(f.reason, "file-fracture");
        EXPECT_LE(f.latency_ticks, 3);
        EXPECT_EQ(f.final_verdict, "freeze");
        break;
      default:
        break;  // stuck pots and the jerk: see docs/experiments/README.md
    }
  }
  std::ostringstream csv;
  writeFaultCsv(csv, rows);
  EXPECT_EQ(split(csv.str(), '\n').size(), static_cast<std::size_t>(o.count) + 1);
}

TEST(Experiments, OneFaultOfTheCampaignRunsAsInTheWholeCampaign) {
  // --only K reruns fault K alone: the draws of the faults before it are
  // made all the same, so its class, scenario, time, channel and outcome are
  // those of row K of the whole campaign, and its trace is written.
  FaultCampaignOptions all;
  all.count = 6;
  const std::vector<FaultRow> rows = runFaultCampaign(all, nullptr);
  const test_support::TempDir traces("fault-only");
  ASSERT_FALSE(traces.path().empty());
  FaultCampaignOptions one = all;
  one.only = 4;
  one.trace_dir = traces.path();
  const std::vector<FaultRow> alone = runFaultCampaign(one, nullptr);
  ASSERT_EQ(alone.size(), 1u);
  EXPECT_EQ(alone[0].index, 4);
  // Every column of its faults.csv row, as the whole campaign wrote it.
  auto csvRow = [](const std::vector<FaultRow>& r, int line) {
    std::ostringstream csv;
    writeFaultCsv(csv, r);
    std::istringstream in(csv.str());
    std::string row;
    for (int i = 0; i <= line; ++i) std::getline(in, row);
    return row;
  };
  EXPECT_EQ(csvRow(alone, 1), csvRow(rows, 5));
  EXPECT_EQ(csvRow(alone, 1).rfind("4,", 0), 0u);
  std::ifstream trace(traces.path() + "/fault_4.csv");
  ASSERT_TRUE(trace.good());
  std::string header, first;
  std::getline(trace, header);
  std::getline(trace, first);
  EXPECT_EQ(header.rfind("t_s,verdict,", 0), 0u);
  EXPECT_FALSE(first.empty());
}

TEST(Experiments, AFallingCuttingTorqueHidesARampFromThePredictiveTrigger) {
  // Seed 2's fault 648 (docs/obstruction.md): a 0.20 mN*m per ms ramp met on
  // 3.78 mN*m of cutting torque, which then fell to nothing beside it. The
  // whole torque rose at no more than 0.124 mN*m per ms, the 35 ms horizon
  // predicted 10.9 mN*m, short of 11, and the threshold answered a tick
  // later: S2 passed by 0.40 mN*m, below the 0.23 bound that assumes the
  // cutting torque holds. A 45 ms horizon covers that one low sample. If the
  // trigger changes, docs/obstruction.md's account of this run changes too.
  FaultCampaignOptions o;
  o.seed = 2;
  o.only = 648;
  const std::vector<FaultRow> at35 = runFaultCampaign(o, nullptr);
  ASSERT_EQ(at35.size(), 1u);
  const FaultRow& f = at35[0];
  ASSERT_EQ(f.fault, firmware::FaultClass::kCanalObstruction);
  EXPECT_NEAR(firmware::obstructionRamp(f.channel), 0.20, 1e-12);
  EXPECT_NEAR(f.obstruction_base_torque * 1e3, 3.78, 0.01);
  EXPECT_TRUE(f.s2_violated);
  EXPECT_NEAR(f.peak_torque * 1e3, 12.40, 0.01);
  // The cutting torque was gone when the file let go: the peak is the
  // obstruction's own torque.
  EXPECT_NEAR(f.peak_torque, f.obstruction_torque_at_release, 1e-5);
  o.torque_prediction_horizon = 0.045;
  const std::vector<FaultRow> at45 = runFaultCampaign(o, nullptr);
  ASSERT_EQ(at45.size(), 1u);
  EXPECT_FALSE(at45[0].s2_violated);
  EXPECT_LT(at45[0].peak_torque, 9e-3);
}

TEST(Experiments, FaultsMdNamesTheCommandThatRerunsEachS2Excess) {
  // Only the runs past S2 are listed, each with the campaign's command and
  // --only its index; none past S2, no list.
  FaultRow ok;
  ok.index = 3;
  ok.fault = firmware::FaultClass::kPotStuck;
  FaultRow over;
  over.index = 648;
  over.fault = firmware::FaultClass::kCanalObstruction;
  over.scenario = "procedure-A1";
  over.channel = 4;  // 0.20 mN*m per ms
  over.s2_violated = true;
  over.peak_torque = 12.40e-3;
  over.peak_apical_force = 1.48;
  const std::string command = "dentibot-experiments faults --out DIR --seed 2 --count 1000";
  std::ostringstream md;
  writeFaultRerunsMarkdown(md, {ok, over}, command);
  EXPECT_NE(md.str().find("- #648 canal-obstruction (procedure-A1, a ramp of 0.20 mN·m per ms): true axial torque up to "
                          "12.40 mN·m, true apical force up to 1.48 N. `" + command + " --only 648`"),
            std::string::npos)
      << md.str();
  EXPECT_EQ(md.str().find("#3 "), std::string::npos) << md.str();
  std::ostringstream none;
  writeFaultRerunsMarkdown(none, {ok}, command);
  EXPECT_TRUE(none.str().empty()) << none.str();
}

TEST(Experiments, TheObstructionRampsReachPastBothDerivedBounds) {
  // docs/obstruction.md derives the fastest ramp the Reverse stops below
  // S2: 0.121 mN*m per ms on the torque threshold, whatever the cutting
  // torque does, and 0.23 with the predictive trigger while the cutting
  // torque does not fall. The campaign's ramps go up to each bound, sample
  // it, and go past the larger one, so its table shows where S2 starts to go.
  EXPECT_EQ(firmware::faultChannelCount(firmware::FaultClass::kCanalObstruction), firmware::kObstructionRampCount);
  EXPECT_EQ(firmware::faultChannelCount(firmware::FaultClass::kPotStuck), 6);
  int up_to_threshold_bound = 0, past_predictive_bound = 0;
  double at_predictive_bound = 0.0;
  for (int ch = 0; ch < firmware::kObstructionRampCount; ++ch) {
    const double r = firmware::obstructionRamp(ch);  // mN*m per ms
    if (ch > 0) {
      EXPECT_GT(r, firmware::obstructionRamp(ch - 1)) << ch;
    }
    if (r <= 0.121) ++up_to_threshold_bound;
    if (r <= 0.23 + 1e-12) at_predictive_bound = r;
    if (r > 0.23 + 1e-12) ++past_predictive_bound;
  }
  EXPECT_GE(up_to_threshold_bound, 3);
  EXPECT_NEAR(at_predictive_bound, 0.23, 1e-12);
  EXPECT_GE(past_predictive_bound, 2);
  // Channels wrap: the campaign's draw is taken modulo the count.
  EXPECT_EQ(firmware::obstructionRamp(firmware::kObstructionRampCount), firmware::obstructionRamp(0));
}

TEST(Experiments, TheObstructionStudyTimesTheReactionChain) {
  // Up to the bound (0.12 mN*m per ms) the torque stays below S2; past it
  // (0.30) it does not, and the file lets go the drive's 13 ms after the
  // first reaction either way. One row per run, in the CSV too.
  ObstructionOptions o;
  o.rates_mNm_per_ms = {0.12, 0.30};
  o.prediction_horizons = {0.0};
  o.runs_per_rate = 2;
  const std::vector<ObstructionRow> rows = runObstructionStudy(o, nullptr);
  ASSERT_EQ(rows.size(), 4u);
  for (const ObstructionRow& r : rows) {
    ASSERT_GE(r.onset, 0.0) << r.rate_mNm_per_ms;
    ASSERT_GE(r.reaction, 0.0) << r.rate_mNm_per_ms;
    ASSERT_GE(r.released, r.reaction) << r.rate_mNm_per_ms;
    EXPECT_NEAR(r.released - r.reaction, 0.013, 0.0015) << r.rate_mNm_per_ms;
    // The obstruction's own torque when it let go is its ramp over that time.
    EXPECT_NEAR(r.obstruction_torque_at_release, r.rate_mNm_per_ms * r.released, 0.0015 * r.rate_mNm_per_ms)
        << r.rate_mNm_per_ms;
    EXPECT_EQ(r.s2_violated, r.rate_mNm_per_ms > 0.2) << r.rate_mNm_per_ms << " peak " << r.peak_torque;
  }
  std::ostringstream csv, md;
  writeObstructionCsv(csv, rows);
  writeObstructionMarkdown(md, rows);
  EXPECT_EQ(split(csv.str(), '\n').size(), rows.size() + 1);
  EXPECT_EQ(split(csv.str(), '\n')[0], kObstructionCsvHeader);
  EXPECT_NE(md.str().find("| threshold | 0.12 | 2 | 2 |"), std::string::npos) << md.str();
}

TEST(Experiments, TheObstructionStudyRunsThePlantAndLoopItIsGiven) {
  // The same seeds and onsets with the lateral friction through the feed
  // chain: the file meets the obstructions in another cut, so the torques
  // differ; the reaction chain is the same.
  ObstructionOptions rigid;
  rigid.rates_mNm_per_ms = {0.12};
  rigid.prediction_horizons = {0.0};
  rigid.runs_per_rate = 3;
  rigid.variant.side_friction_in_chain = false;
  ObstructionOptions chain = rigid;
  chain.variant.side_friction_in_chain = true;
  const std::vector<ObstructionRow> a = runObstructionStudy(rigid, nullptr);
  const std::vector<ObstructionRow> b = runObstructionStudy(chain, nullptr);
  ASSERT_EQ(a.size(), b.size());
  double largest_difference = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].armed_at, b[i].armed_at);
    ASSERT_GE(b[i].released, b[i].reaction);
    EXPECT_NEAR(b[i].released - b[i].reaction, 0.013, 0.0015);
    largest_difference = std::fmax(largest_difference, std::fabs(a[i].peak_torque - b[i].peak_torque));
  }
  EXPECT_GT(largest_difference, 1e-4);  // N*m: 0.1 mN*m
}

// The loop variant: the defaults spell nothing; each departure is spelled
// as `dentibot sim` and `dentibot-experiments` take it, and lands in the
// run's configuration.
TEST(Experiments, TheLoopVariantSpellsAndAppliesEachDeparture) {
  const LoopVariant defaults;
  EXPECT_EQ(variantOptions(defaults), "");
  firmware::SimRunConfig c;
  defaults.applyTo(c);
  EXPECT_EQ(c.pose_estimator.measurement, control::StringMeasurement::kStringCells);
  EXPECT_LT(c.patient_speed_sigmas, 0.0);  // the controller's own default
  LoopVariant v;
  v.string_cells = false;
  v.speed_sigmas = 3.0;
  v.loop_on_estimator = true;
  EXPECT_EQ(variantOptions(v), " --loop-pose estimator --string-measurement pose --speed-sigmas 3");
  v.applyTo(c);
  EXPECT_EQ(c.pose_estimator.measurement, control::StringMeasurement::kPtmPose);
  EXPECT_EQ(c.patient_speed_sigmas, 3.0);
  EXPECT_TRUE(c.loop_on_estimator);
  v.speed_sigmas = 2.5;
  EXPECT_NE(variantOptions(v).find(" --speed-sigmas 2.5"), std::string::npos);
}

// The soak's continuous controller is configured as its treatments are:
// the estimator's reading of the strings (and the loop's pose) reach it
// too. It ran on the defaults whatever the options once.
TEST(Experiments, TheSoaksContinuousControllerTakesTheTreatmentsOptions) {
  SoakOptions o;
  o.hours = 0.01;  // 36 s
  o.threads = 1;
  o.variant.string_cells = true;
  const SoakResult cells = runSoak(o, nullptr);
  o.variant.string_cells = false;
  const SoakResult pose = runSoak(o, nullptr);
  firmware::SimRunConfig c;
  c.scenario = firmware::Scenario::kRandom;
  c.scheme = control::ControlScheme::kHybrid;
  c.patient_speed = 2.5e-3;
  c.duration = 36.0;
  c.seed = o.seed;
  c.pose_estimator.measurement = control::StringMeasurement::kPtmPose;
  const firmware::SimRunResult alone = firmware::runSimulation(c);
  ASSERT_EQ(pose.continuous.ticks, alone.ticks);
  EXPECT_EQ(pose.continuous.max_innovation_sum, alone.max_innovation_sum);
  EXPECT_EQ(pose.continuous.estimator_error.rms_translation, alone.estimator_error.rms_translation);
  EXPECT_NE(cells.continuous.max_innovation_sum, pose.continuous.max_innovation_sum);
  EXPECT_NE(cells.continuous.estimator_error.rms_translation, pose.continuous.estimator_error.rms_translation);
}

// The soak's bookkeeping: the continuous run's hours hold every tick; the
// procedures are the shortest prefix in index order whose simulated time
// covers the target, the same ones whatever the number of threads; the
// first one run again comes out the same; without a counter the heap
// figures say "not counted" (-1), never 0.
TEST(Experiments, TheSoakCoversItsHoursWithTheSameTreatmentsWhateverTheThreads) {
  SoakOptions o;
  o.hours = 0.01;  // 36 s: one treatment covers it
  o.threads = 1;
  const SoakResult one = runSoak(o, nullptr);
  o.threads = 2;
  const SoakResult two = runSoak(o, nullptr);
  for (const SoakResult* s : {&one, &two}) {
    ASSERT_EQ(s->hours.size(), 1u);
    EXPECT_EQ(s->hours[0].ticks, 3600u);
    EXPECT_EQ(s->continuous.ticks, 3600u);
    EXPECT_EQ(s->hours[0].heap_allocations, -1);
    EXPECT_FALSE(s->heap_counted);
    ASSERT_FALSE(s->procedures.empty());
    double before_last = 0;
    for (std::size_t i = 0; i + 1 < s->procedures.size(); ++i) before_last += s->procedures[i].simulated;
    EXPECT_LT(before_last, 36.0);
    EXPECT_GE(before_last + s->procedures.back().simulated, 36.0);
    for (std::size_t i = 0; i < s->procedures.size(); ++i) {
      const SoakProcedure& p = s->procedures[i];
      EXPECT_EQ(p.index, static_cast<int>(i));
      EXPECT_EQ(p.span.ticks, p.result.ticks);
      EXPECT_EQ(p.span.heap_allocations, -1);
      EXPECT_GE(p.speed, 1.5e-3);
      EXPECT_LE(p.speed, 2.5e-3);
      EXPECT_EQ(p.file_count, p.model[0] == 'A' ? 3 : 6);
      // Every task of every tick was timed.
      std::uint64_t runs = 0;
      for (const std::uint64_t n : p.span.cpu_histogram) runs += n;
      std::uint64_t executive_runs = 0;
      for (const firmware::TaskStats& t : p.result.executive.tasks) executive_runs += t.runs;
      EXPECT_EQ(runs, executive_runs);
    }
    EXPECT_TRUE(s->repeat_identical) << s->repeat_difference;
  }
  ASSERT_EQ(one.procedures.size(), two.procedures.size());
  for (std::size_t i = 0; i < one.procedures.size(); ++i) {
    EXPECT_EQ(one.procedures[i].model, two.procedures[i].model);
    EXPECT_EQ(one.procedures[i].seed, two.procedures[i].seed);
    EXPECT_EQ(one.procedures[i].result.ticks, two.procedures[i].result.ticks);
    EXPECT_EQ(one.procedures[i].result.max_apical_force, two.procedures[i].result.max_apical_force);
  }
  EXPECT_EQ(one.hours[0].rms_translation, two.hours[0].rms_translation);
  std::ostringstream md;
  writeSoakMarkdown(md, one);
  EXPECT_NE(md.str().find("| heap allocations from the first tick to the last | not counted | not counted |"), std::string::npos);
  int s2 = 0;
  for (const SoakProcedure& p : one.procedures) s2 += p.result.max_apical_force > 3.9 || p.result.max_true_axial_torque > 12e-3;
  EXPECT_NE(md.str().find("axial torque above 12 mN·m) | | " + std::to_string(s2) + " |"), std::string::npos);
}

// The command the soak prints for a treatment that did not succeed names
// its model, files, motion, speed (to the hundredth of mm/s it was drawn
// at) and seed, with the pre-clinical evaluation's k_f, start and limit.
TEST(Experiments, ASoakTreatmentNamesTheCommandThatRerunsIt) {
  SoakProcedure p;
  p.model = "B3";
  p.files = "SX S1 S2 F1 F2 F3";
  p.motion = "random";
  p.speed = 2.13e-3;
  p.seed = 42;
  EXPECT_EQ(soakProcedureCommand(p),
            "dentibot sim --procedure --canal B3 --file SX,S1,S2,F1,F2,F3 --scenario random --speed 2.13 --kf 0 "
            "--depth -1 --duration 900 --seed 42");
  // A soak run with other options names them too, as dentibot sim spells them.
  p.fracture_check = false;
  p.fracture_loaded_torque = 1e-3;
  p.variant.apical_hold = false;
  p.variant.side_friction_in_chain = false;
  p.torque_prediction_horizon = 0.0;
  EXPECT_EQ(soakProcedureCommand(p),
            "dentibot sim --procedure --canal B3 --file SX,S1,S2,F1,F2,F3 --scenario random --speed 2.13 --kf 0 "
            "--depth -1 --duration 900 --seed 42 --fracture-check off --fracture-loaded-torque 1.00 --apical-hold off --side-friction rigid "
            "--reverse-prediction 0");
}

TEST(Experiments, TheFileStiffnessTableIsTheCantileverAtTheEntrance) {
  // SPEC 6's uniform section by hand: k = 3 E I / L^3, L from the chuck to
  // the entrance (5 mm neck + 16 mm - depth); the loop gain k_a k T / b_a
  // with the published 0.8, 50 ms, 40 N s/m.
  const std::vector<FileStiffnessRow> rows = fileStiffness();
  ASSERT_EQ(rows.size(), 6u * 13u);
  const double EI = 80e9 * control::kPi * std::pow(0.6e-3, 4) / 64.0;
  for (const FileStiffnessRow& r : rows) {
    const double L = 0.021 - r.depth_mm * 1e-3;
    EXPECT_NEAR(r.k_spec_N_m, 3 * EI / (L * L * L), 1e-9 * r.k_spec_N_m) << r.file << " " << r.depth_mm;
    EXPECT_NEAR(r.loop_gain_spec, 0.8 / 40.0 * 0.05 * r.k_spec_N_m, 1e-12);
    EXPECT_NEAR(r.loop_gain_tapered / r.loop_gain_spec, r.k_tapered_N_m / r.k_spec_N_m, 1e-12);
    // Every file's top is wider than 0.6 mm: from 2 mm in, stiffer than SPEC 6's.
    if (r.depth_mm >= 2) {
      EXPECT_GT(r.k_tapered_N_m, r.k_spec_N_m) << r.file << " " << r.depth_mm;
    }
  }
  std::ostringstream csv;
  writeFileStiffnessCsv(csv, rows);
  const std::vector<std::string> lines = split(csv.str(), '\n');
  ASSERT_EQ(lines.size(), rows.size() + 1);
  EXPECT_EQ(lines[0], kFileStiffnessCsvHeader);
  EXPECT_EQ(split(lines[1], ',').size(), split(lines[0], ',').size());
}
