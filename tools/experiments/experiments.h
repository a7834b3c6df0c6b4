// The paper's evaluation protocols (SPEC 11.1-11.3) run in simulation: the
// controller under its executive against the plant (firmware/sim_run.h),
// or, for the PTM accuracy, the pot/ADC chain and the PTM solver against
// known anchor motions. Each experiment returns one row per run; the
// writers turn rows into CSV and Markdown. Host tool code.
#pragma once

#include <array>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "dentibot/firmware/sim_run.h"

namespace dentibot::experiments {

using Progress = std::function<void(const std::string&)>;

// One closed-loop run: its configuration, result and (optional) trace file.
struct ClosedLoopRun {
  std::string label;
  firmware::SimRunConfig config;
  firmware::SimRunResult result;
  std::string trace_path;  // empty: no trace written
};

// Runs config, writing the per-tick trace to trace_path when not empty.
ClosedLoopRun runClosedLoop(const std::string& label, const firmware::SimRunConfig& config,
                            const std::string& trace_path);

// The options of the position loop and the plant that alignment,
// preclinical, faults, obstruction and soak share, with the programs'
// defaults; applyTo sets them on a run.
struct LoopVariant {
  bool apical_hold = true;              // false: the published z admittance (docs/control-gains.md)
  bool tooth_feedforward = false;       // scheme c: the tooth's velocity added to the PD (docs/control-gains.md)
  bool loop_on_estimator = false;       // the loop follows the Kalman estimator (false: the tracker)
  bool side_friction_in_chain = true;   // the plant: lateral wall friction through the feed chain (docs/file-model.md)
  bool stop_feed_at_file = true;        // scheme c: a feed stops where the file is (docs/control-gains.md)
  // The pose estimator reads each string's cell (false: the PTM's pose).
  bool string_cells = control::PatientPoseEstimatorConfig{}.measurement == control::StringMeasurement::kStringCells;
  // S3 judges the estimator's speeds less this many of their sigmas (< 0:
  // the controller's default, ControllerConfig::patient_speed_sigmas).
  double speed_sigmas = -1.0;
  void applyTo(firmware::SimRunConfig& c) const;
};

// The command-line options (as `dentibot sim` and `dentibot-experiments`
// spell them, each with its leading space) that set the variant's
// departures from the defaults; empty for the defaults.
std::string variantOptions(const LoopVariant& v);

// ------------------------------------------------------------ alignment
// SPEC 11.3: schemes (a), (b), (c) x mean patient speeds, the file sitting
// `depth` into the canal, the jaw on the slanted circle.
struct AlignmentOptions {
  std::vector<control::ControlScheme> schemes{control::ControlScheme::kAdmittanceOnly,
                                              control::ControlScheme::kAdmittanceFlexibility,
                                              control::ControlScheme::kHybrid};
  std::vector<double> speeds{0.0015, 0.0020, 0.0025};  // m/s
  double duration = 60.0;                               // s per run
  double depth = 0.006;                                 // m
  const sim::CanalModel* canal = nullptr;               // nullptr: A1, the acrylic model (SPEC 11.3)
  double k_f = -1.0;                                    // N/m; < 0: published
  double pose_filter_theta = 0.9;                       // 0: the raw PTM pose
  LoopVariant variant;                      // the loop's and the plant's options (defaults)
  std::uint32_t seed = 1;
  firmware::SensorRealism sensors = firmware::SensorRealism::kRealistic;
  std::string trace_dir;  // empty: no traces
};

std::vector<ClosedLoopRun> runAlignment(const AlignmentOptions& options, const Progress& progress);

// The CSV's columns: the fixed set first, then run details.
extern const char* const kAlignmentCsvHeader;
void writeAlignmentCsv(std::ostream& out, const std::vector<ClosedLoopRun>& runs);
void writeAlignmentMarkdown(std::ostream& out, const std::vector<ClosedLoopRun>& runs);

// ------------------------------------------------------------ params
// SPEC 11.1, the 1-D linear platform: a ramp at 13.3 mm/s for 10 s along x
// of {F} against the file in the straight hole L1, the robot following
// through the admittance controller with the flexibility compensator
// (scheme b, no PTM). Three sweeps:
//   ka     k_a (x, y) 1.60 .. 0.64 with k_f = 1 N/mm, 12 mm deep
//   kf     k_f 0 .. 1.2 N/mm with k_a = 0.8 at depth 0
//   depth  12, 9, 6, 3, 0 mm, without (k_f = 0) and with (published k_f)
// Depth 0 ("only the tip touching") runs with the tip 1 mm in the hole:
// the contact model needs a station of the file inside the block.
struct ParamsOptions {
  double ramp_speed = 13.3e-3;  // m/s
  double ramp_duration = 10.0;  // s
  double duration = 15.0;       // s per run (ramp from 1 s)
  double touch_depth = 1e-3;    // m, what depth 0 runs as
  firmware::FileSection file_section = firmware::FileSection::kSpecUniform;
  bool side_friction_in_chain = true;   // the plant: lateral wall friction through the feed chain
  std::uint32_t seed = 1;
  firmware::SensorRealism sensors = firmware::SensorRealism::kRealistic;
  std::string trace_dir;
};

struct ParamsRun {
  std::string sweep;  // ka, kf, depth
  double k_a = 0, k_f_N_mm = 0, depth_mm = 0;
  ClosedLoopRun run;
};

std::vector<ParamsRun> runParams(const ParamsOptions& options, const Progress& progress);
extern const char* const kParamsCsvHeader;
void writeParamsCsv(std::ostream& out, const std::vector<ParamsRun>& runs);
void writeParamsMarkdown(std::ostream& out, const std::vector<ParamsRun>& runs);

// ------------------------------------------------------------ preclinical
// SPEC 11.4: the full procedure on every canal model, the patient on the
// alignment circle, the simulated dentist starting, signalling the apex and
// changing files: A1-A5 with SX, S1, S2; B1-B5 with SX, S1, S2, F1, F2, F3.
struct PreclinicalOptions {
  double speed = 2.5e-3;      // m/s, the patient's mean speed
  double k_f = 0.0;           // N/m (the published 800 N/m is unstable in the canal)
  double start_depth = -1e-3; // m: the tip above the entrance
  double max_duration = 900;  // s per model
  double torque_prediction_horizon = -1.0;  // s, the predictive Reverse (< 0: the controller's default, 35 ms)
  double patient_speed_tolerance = -1.0;    // S3's tolerance (< 0: the supervisor's default)
  bool file_fracture_check = true;          // the supervisor's fracture check (docs/fracture.md)
  double fracture_loaded_torque = -1.0;     // N*m, its loaded torque (< 0: the supervisor's default)
  bool freeze_yield = true;                 // the frozen arm's yield to a growing load (docs/freeze-yield.md)
  LoopVariant variant;                      // the loop's and the plant's options (defaults)
  firmware::FileSection file_section = firmware::FileSection::kSpecUniform;
  std::uint32_t seed = 1;
  firmware::SensorRealism sensors = firmware::SensorRealism::kRealistic;
  std::string trace_dir;
};

struct PreclinicalRow {
  std::string model, files;
  ClosedLoopRun run;
  int file_count = 0;
  bool success = false;
  std::string outcome;  // what ended the treatment
};

std::vector<PreclinicalRow> runPreclinical(const PreclinicalOptions& options, const Progress& progress);
extern const char* const kPreclinicalCsvHeader;
void writePreclinicalCsv(std::ostream& out, const std::vector<PreclinicalRow>& rows);
void writePreclinicalMarkdown(std::ostream& out, const std::vector<PreclinicalRow>& rows);

// ------------------------------------------------------------ file stiffness
// The plant's file as a cantilever from the chuck (sim/file_contact.h): the
// lateral stiffness of a contact at the canal entrance, 1 / G_ee with e the
// station at the entrance for a tip `depth` inside (a whole number of mm:
// the stations are 1 mm apart), for SPEC 6's uniform 0.6 mm section and
// for the file's own tapered section, and what each makes of the outer
// loop's gain per sample k_a k T / b_a at the published x gains.
struct FileStiffnessRow {
  std::string file;  // SX, S1, S2, F1, F2, F3
  int depth_mm = 0;
  double entrance_diameter_mm = 0;  // the file's diameter at the entrance
  double k_spec_N_m = 0, k_tapered_N_m = 0;
  double loop_gain_spec = 0, loop_gain_tapered = 0;
};
std::vector<FileStiffnessRow> fileStiffness();
extern const char* const kFileStiffnessCsvHeader;
void writeFileStiffnessCsv(std::ostream& out, const std::vector<FileStiffnessRow>& rows);
void writeFileStiffnessMarkdown(std::ostream& out, const std::vector<FileStiffnessRow>& rows);

// ------------------------------------------------------------ faults
// A seeded campaign of faults injected at the device seams (pots' ADC, the
// Meca500's port, the ATI board's CAN link and status word, the patient),
// each in a short run of scheme (c) on one of three scenarios, classes in
// turn; per fault whether the supervisor left OK after the injection, how
// many ticks it took, and whether the plant's truth exceeded S2.
struct FaultCampaignOptions {
  int count = 1000;
  std::uint32_t seed = 1;
  double torque_prediction_horizon = -1.0;  // s, the predictive Reverse (< 0: the controller's default, 35 ms)
  bool file_fracture_check = true;          // the supervisor's fracture check (docs/fracture.md)
  double fracture_loaded_torque = -1.0;     // N*m, its loaded torque (< 0: the supervisor's default)
  bool ptm_consistency_check = true;        // the supervisor's PTM-consistency check (docs/pose-estimator.md)
  bool freeze_yield = true;                 // the frozen arm's yield to a growing load (docs/freeze-yield.md)
  LoopVariant variant;                      // the loop's and the plant's options (defaults)
  // How long each run goes on after its injection (the procedure's
  // classes 1.5 s more: their fault takes effect at the file's next cut).
  double run_after = 1.5;                   // s
  firmware::SensorRealism sensors = firmware::SensorRealism::kRealistic;
  // >= 0: run only the fault of this index (as in faults.csv), the same run
  // as in the whole campaign (every draw before it is made all the same),
  // its per-tick trace in trace_dir/fault_<index>.csv when trace_dir is set.
  int only = -1;
  std::string trace_dir;
};

struct FaultRow {
  int index = 0;
  firmware::FaultClass fault = firmware::FaultClass::kNone;
  std::string scenario;
  double at = 0;
  int channel = 0;
  bool took_effect = true;   // the fault happened within the run (an obstruction met, a fracture broke)
  bool false_alarm = false;  // the verdict left OK before the injection
  bool detected = false;
  double latency_ticks = -1;
  std::string reason;
  bool s2_violated = false;
  double peak_torque = 0;        // N*m, true, every plant step
  double peak_apical_force = 0;  // N
  // Until the first verdict other than OK (SimRunResult::max_*_until_non_ok).
  double error_until_non_ok = 0;          // m
  double apical_force_until_non_ok = 0;   // N
  // Stuck pots: the string's true travel from where it stuck
  // (SimRunResult::stuck_travel_*), and whether the supervisor answered
  // within 0.5 s of the injection.
  double stuck_travel_half_second = 0;    // m
  double stuck_travel_until_non_ok = 0;   // m
  double stuck_error_growth = 0;          // m, SimRunResult::stuck_error_growth_until_non_ok
  double stuck_error_growth_half_second = 0;  // m, SimRunResult::stuck_error_growth_half_second
  bool detected_within_half_second = false;
  std::string final_verdict;
  // Obstructions: the torque the file met it on, and the obstruction's own
  // torque and time after its onset when the file let go (-1: never); the
  // peak less these two is how far the cutting torque rose beside the ramp.
  double obstruction_base_torque = 0;        // N*m
  double obstruction_torque_at_release = 0;  // N*m
  double obstruction_released_after = -1;    // s
};

std::vector<FaultRow> runFaultCampaign(const FaultCampaignOptions& options, const Progress& progress);
extern const char* const kFaultCsvHeader;
void writeFaultCsv(std::ostream& out, const std::vector<FaultRow>& rows);
void writeFaultSummaryMarkdown(std::ostream& out, const std::vector<FaultRow>& rows);
// The runs that exceeded S2 in the plant's truth, one line each with the
// command that reruns it alone: `command` (the campaign's, ending in its
// --count) followed by --only and the fault's index. Nothing when none did.
void writeFaultRerunsMarkdown(std::ostream& out, const std::vector<FaultRow>& rows, const std::string& command);

// ------------------------------------------------------------ obstruction
// The canal obstruction at ramps from slow to far past what can be stopped:
// per ramp, runs of the procedure (the F1 file started 7 mm deep in A1, the
// patient still, the obstruction armed at a seeded time between 1 and 4 s
// while the file cuts); per run the reaction chain in the plant's truth:
// the cutting torque it rose on, the controller's first safe reaction (the
// state machine's Reverse or an override) after its onset, when the file
// let go of it (stopped or turning back), and the peak torque.
// Each ramp under each Reverse trigger, the same seeds and times: the
// torque threshold alone (horizon 0), with the predictive trigger at 35 ms
// (the default) and at 45 ms (docs/obstruction.md, "A longer horizon").
struct ObstructionOptions {
  std::vector<double> rates_mNm_per_ms{0.05, 0.08, 0.10, 0.12, 0.15, 0.20, 0.25, 0.30, 0.40, 0.50, 0.75, 1.00};
  std::vector<double> prediction_horizons{0.0, 0.035, 0.045};  // s
  int runs_per_rate = 10;
  std::uint32_t seed = 1;
  firmware::SensorRealism sensors = firmware::SensorRealism::kRealistic;
  LoopVariant variant;
};

struct ObstructionRow {
  double prediction_horizon = 0;  // s, 0: the threshold alone
  double rate_mNm_per_ms = 0;
  double armed_at = 0;            // s
  double onset = -1;              // s, the file turned forward into it (-1: never)
  double base_torque = 0;         // N*m, the cutting torque at its onset
  double reaction = -1;           // s after the onset: the first safe reaction (-1: none)
  std::string reaction_name;      // which
  double released = -1;           // s after the onset: the file let go (-1: not within the run)
  double obstruction_torque_at_release = 0;  // N*m
  double peak_torque = 0;         // N*m, true, every plant step
  double peak_apical_force = 0;   // N
  bool s2_violated = false;
};

std::vector<ObstructionRow> runObstructionStudy(const ObstructionOptions& options, const Progress& progress);
extern const char* const kObstructionCsvHeader;
void writeObstructionCsv(std::ostream& out, const std::vector<ObstructionRow>& rows);
void writeObstructionMarkdown(std::ostream& out, const std::vector<ObstructionRow>& rows);


// ------------------------------------------------------------ ptm-accuracy
// SPEC 11.2: the PTM base fixed, the anchor moved along known motions (15 mm
// strokes along x, y, z of {B} at 2.5 mm/s, a helix spanning the S1
// cylinder, 6 deg / 15 s sinusoids on roll, pitch, yaw and all three);
// string lengths through the simulated pots and ADC, the real pot driver and
// the warm-started PTM solver at 100 Hz; errors against the true pose.
struct PtmAccuracyOptions {
  std::uint32_t seed = 1;
  firmware::SensorRealism sensors = firmware::SensorRealism::kRealistic;
  double rate_hz = 100.0;
  std::string trace_dir;
};

struct PtmAccuracyRow {
  std::string motion;
  long samples = 0, failures = 0;
  std::array<double, 3> mean_abs_error_mm{};  // x, y, z of {B}
  double mean_position_error_mm = 0, max_position_error_mm = 0;
  double mean_orientation_error_deg = 0, max_orientation_error_deg = 0;  // geodesic: angle of R_est R_true^T
  // The quaternion distance SPEC 11.2 names, arccos |q_est . q_true|
  // (control::quaternionDistance): half the geodesic angle.
  double mean_quaternion_distance_deg = 0, max_quaternion_distance_deg = 0;
  std::string trace_path;
};

std::vector<PtmAccuracyRow> runPtmAccuracy(const PtmAccuracyOptions& options, const Progress& progress);
extern const char* const kPtmAccuracyCsvHeader;
void writePtmAccuracyCsv(std::ostream& out, const std::vector<PtmAccuracyRow>& rows);
void writePtmAccuracyMarkdown(std::ostream& out, const std::vector<PtmAccuracyRow>& rows);

// ------------------------------------------------------------- calibration
// The rig's calibrations (firmware/sim_calibration.h) over consecutive
// seeds: each calibration's error against the plant's truth, and the
// alignment circle in free air (scheme c, 60 s at 2.5 mm/s) on the rig
// built to its drawings and on the toleranced, calibrated rig.
struct CalibrationSurveyOptions {
  std::uint32_t first_seed = 1;
  int seeds = 10;
  double duration = 60.0;  // s, each alignment run
};

struct CalibrationRow {
  std::uint32_t seed = 0;
  firmware::CalibrationErrors errors;
  double rms_translation_design_mm = 0, rms_translation_calibrated_mm = 0;
  double rms_rotation_design_deg = 0, rms_rotation_calibrated_deg = 0;
};

std::vector<CalibrationRow> runCalibrationSurvey(const CalibrationSurveyOptions& options, const Progress& progress);
extern const char* const kCalibrationCsvHeader;
void writeCalibrationCsv(std::ostream& out, const std::vector<CalibrationRow>& rows);
void writeCalibrationMarkdown(std::ostream& out, const std::vector<CalibrationRow>& rows);

// ------------------------------------------------------------ estimator
// The Kalman patient-pose estimator (control/patient_pose_estimator.h) in
// the alignment scenario (scheme c, k_f = 0, the file 6 mm deep in A1, the
// jaw on the slanted circle): its true error, the alpha-beta tracker's and
// the raw PTM pose's, and the peak speeds true and estimated, for each speed
// and seed on the rig built to its drawings and on the toleranced,
// calibrated rig; then at the fastest speed, the first seed and the design
// rig, a sweep of the motion model's two densities about their defaults.
struct EstimatorOptions {
  std::vector<double> speeds{0.0015, 0.0020, 0.0025};  // m/s
  std::uint32_t first_seed = 1;
  int seeds = 5;
  double duration = 60.0;  // s per run
  firmware::SensorRealism sensors = firmware::SensorRealism::kRealistic;
  control::StringMeasurement measurement = control::StringMeasurement::kStringCells;
};

struct EstimatorRow {
  bool sweep = false;  // a run of the density sweep
  ClosedLoopRun run;
};

std::vector<EstimatorRow> runEstimator(const EstimatorOptions& options, const Progress& progress);
extern const char* const kEstimatorCsvHeader;
void writeEstimatorCsv(std::ostream& out, const std::vector<EstimatorRow>& rows);
void writeEstimatorMarkdown(std::ostream& out, const std::vector<EstimatorRow>& rows);

// ------------------------------------------------------------ soak
// Long running, two parts, each `hours` of simulated time:
// - continuous: one controller under its executive without a restart,
//   scheme (c) tracking the jaw in random motion (bounded by 2.5 mm/s and
//   1 deg/s), the file in free air; the figures hour by hour;
// - procedures: randomized treatments back to back until their simulated
//   time adds up to `hours`: each a model of A1-B5 with its published
//   files, the patient on the alignment circle or in random motion at a
//   mean speed of 1.5-2.5 mm/s, its own seed (the rig's tolerances and
//   calibrations, the sensors' noise, the motion). Each treatment is its
//   own controller, as on the robot, whose canal model is its
//   configuration (one controller start per tooth).
// In every run: each task's CPU time on this host against its budget in
// the executive's task table, the heap allocations from the first tick to
// the last (when a counter is given), and the executive's own counts. At
// the end the first procedure runs again and must come out the same bit
// for bit: nothing is carried from one controller to the next.
struct SoakOptions {
  double hours = 24.0;  // simulated, of each part
  std::uint32_t seed = 1;
  int threads = 2;      // runs at a time, each on its own thread
  // The calling thread's count of operator new calls
  // (tools/common/heap_counter.h); none: allocations are not counted.
  long (*thread_heap_allocations)() = nullptr;
  bool file_fracture_check = true;  // the treatments' supervisor checks for a broken file (docs/fracture.md)
  double fracture_loaded_torque = -1.0;  // N*m, its loaded torque (< 0: the supervisor's default)
  firmware::SensorRealism sensors = firmware::SensorRealism::kRealistic;
  // The treatments' loop and plant options, and their predictive Reverse
  // (s; < 0: the controller's default, 35 ms; docs/obstruction.md).
  LoopVariant variant;
  double torque_prediction_horizon = -1.0;
};

// A span of a run: an hour of the continuous run, or a whole procedure.
struct SoakSpan {
  double from = 0, to = 0;  // s
  std::uint64_t ticks = 0;
  double rms_translation = 0, max_translation = 0;  // m, the true tooth pose in {F} against the start
  double rms_rotation = 0, max_rotation = 0;        // rad
  std::uint64_t ptm_failed_ticks = 0;  // ticks whose PTM solve did not converge
  int max_ptm_iterations = 0;
  std::uint64_t non_ok_ticks = 0;      // the supervisor's verdict other than OK
  double max_force = 0;                // N, |measured force on the file|
  double max_p_adm = 0;                // m, |the admittance's offset|, translation
  std::array<std::int64_t, firmware::kTaskCount> max_task_cpu_ns{};
  // Every task run by its CPU time: below 10, 20, 50, 100, 200, 500 µs,
  // 1, 2, 5 ms, and beyond.
  static constexpr std::array<double, 9> kCpuBinEdges_us{10, 20, 50, 100, 200, 500, 1000, 2000, 5000};
  std::array<std::uint64_t, 10> cpu_histogram{};
  double max_task_cpu_at = -1;  // s, the record before the largest of them ran (0: the first tick)
  std::array<std::uint64_t, firmware::kTaskCount> over_budget{};  // runs whose CPU time passed the task's budget
  long heap_allocations = -1;          // operator new calls in the span (-1: not counted)
};

struct SoakProcedure {
  int index = 0;
  std::string model, files, motion;  // motion: circle | random
  int file_count = 0;
  double speed = 0;                  // m/s, the patient's mean speed
  std::uint32_t seed = 0;
  bool fracture_check = true;        // the supervisor's fracture check was on
  double fracture_loaded_torque = -1.0;  // N*m, its loaded torque (< 0: the default)
  LoopVariant variant;               // the loop's and the plant's options it ran with
  double torque_prediction_horizon = -1.0;  // s, its predictive Reverse (< 0: the default)
  firmware::SimRunResult result;
  bool success = false;              // as in the pre-clinical evaluation
  std::string outcome;
  double simulated = 0;              // s
  SoakSpan span;
};

struct SoakResult {
  std::vector<SoakSpan> hours;       // the continuous run, hour by hour
  firmware::SimRunResult continuous;
  std::vector<SoakProcedure> procedures;
  bool heap_counted = false;
  bool repeat_identical = false;     // the first procedure run again
  std::string repeat_difference;     // what differed (empty: nothing)
  double wall_seconds = 0;
};

SoakResult runSoak(const SoakOptions& options, const Progress& progress);
// The command that reruns one procedure of the soak on its own.
std::string soakProcedureCommand(const SoakProcedure& p);
extern const char* const kSoakHoursCsvHeader;
extern const char* const kSoakProceduresCsvHeader;
void writeSoakHoursCsv(std::ostream& out, const SoakResult& soak);
void writeSoakProceduresCsv(std::ostream& out, const SoakResult& soak);
void writeSoakMarkdown(std::ostream& out, const SoakResult& soak);

}  // namespace dentibot::experiments
