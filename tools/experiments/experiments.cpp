#include "experiments.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <cstdio>
#include <iomanip>
#include <algorithm>
#include <chrono>
#include <mutex>
#include <numeric>
#include <sstream>
#include <thread>

#include <Eigen/Eigenvalues>

#include "dentibot/control/patient_pose_estimator.h"
#include "dentibot/control/ptm.h"
#include "dentibot/control/ptm_workspace.h"
#include "dentibot/control/system_geometry.h"
#include "dentibot/firmware/sim_calibration.h"
#include "dentibot/firmware/sim_fault_injector.h"
#include "dentibot/firmware/sim_metrics.h"
#include "dentibot/fsm/procedure_state_machine.h"
#include "dentibot/sim/file_contact.h"
#include "dentibot/sim/file_size.h"
#include "dentibot/sim/xorshift.h"

namespace dentibot::experiments {

using namespace control;

namespace {

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

const char* verdictName(firmware::Verdict v) { return firmware::toString(v); }

std::string freezeCell(const firmware::SimRunResult& r) {
  if (r.verdict != firmware::Verdict::kFreeze) return r.hrc_ticks > 0 ? "ok, HRC for " + std::to_string(r.hrc_ticks) + " ticks" : "ok";
  return std::string("FREEZE at ") + fixed(r.freeze_time, 2) + " s (" + firmware::toString(r.reason) + ")";
}

std::string tracePath(const std::string& dir, const std::string& label) {
  return dir.empty() ? std::string() : dir + "/" + label + ".csv";
}

// Trace files: a file that cannot be opened or written whole ends the
// experiment (the caller reports it), never a silently short trace.
std::FILE* openTrace(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error(path + ": " + std::strerror(errno));
  return f;
}

void closeTrace(std::FILE* f, const std::string& path) {
  if (f == nullptr) return;
  const bool write_error = std::ferror(f) != 0;
  const int err = errno;
  const bool closed = std::fclose(f) == 0;
  if (write_error || !closed) throw std::runtime_error(path + ": " + std::strerror(write_error ? err : errno));
}


// Who answered, for the tables.
std::string reactionName(const firmware::SafeReaction& s) {
  if (s.t < 0) return "none";
  return s.by_state_machine ? std::string("state machine: ") + fsm::toString(s.transition)
                            : std::string("supervisor: ") + firmware::toString(s.reason);
}
}  // namespace

ClosedLoopRun runClosedLoop(const std::string& label, const firmware::SimRunConfig& config,
                            const std::string& trace_path) {
  ClosedLoopRun run;
  run.label = label;
  run.config = config;
  std::FILE* trace = nullptr;
  if (!trace_path.empty()) {
    trace = openTrace(trace_path);
    run.trace_path = trace_path;
  }
  run.config.trace_csv = trace;
  run.config.progress = nullptr;
  run.result = firmware::runSimulation(run.config);
  run.config.trace_csv = nullptr;
  closeTrace(trace, trace_path);
  return run;
}

// ------------------------------------------------------------ alignment

std::vector<ClosedLoopRun> runAlignment(const AlignmentOptions& o, const Progress& progress) {
  std::vector<ClosedLoopRun> runs;
  // As published: the file sits in the acrylic canal model.
  const sim::CanalModel* canal = o.canal != nullptr ? o.canal : sim::findCanalModel("A1");
  const std::size_t total = o.schemes.size() * o.speeds.size();
  for (const ControlScheme scheme : o.schemes) {
    for (const double v : o.speeds) {
      firmware::SimRunConfig c;
      c.scenario = firmware::Scenario::kAlignmentCircle;
      c.scheme = scheme;
      c.patient_speed = v;
      c.duration = o.duration;
      c.sensors = o.sensors;
      c.seed = o.seed;
      c.canal = canal;
      c.insertion_depth = o.depth;
      c.k_f = o.k_f;
      c.pose_filter_theta = o.pose_filter_theta;
      o.variant.applyTo(c);
      const std::string label = std::string("alignment_") + toString(scheme) + "_" + fixed(v * 1e3, 1);
      runs.push_back(runClosedLoop(label, c, tracePath(o.trace_dir, label)));
      const firmware::SimRunResult& r = runs.back().result;
      if (progress) {
        progress("[" + std::to_string(runs.size()) + "/" + std::to_string(total) + "] scheme " + toString(scheme) +
                 ", " + fixed(v * 1e3, 1) + " mm/s: RMS " + fixed(r.rms_translation_error * 1e3, 3) + " mm, " +
                 fixed(radToDeg(r.rms_rotation_error), 3) + " deg, " + freezeCell(r));
      }
    }
  }
  return runs;
}

const char* const kAlignmentCsvHeader =
    "scheme,speed_mm_s,e_x_mm,e_y_mm,e_z_mm,e_phi_deg,e_psi_deg,e_theta_deg,"
    "f_x_N,f_y_N,f_z_N,tau_x_mNm,tau_y_mNm,tau_z_mNm,"
    "rms_error_mm,max_error_mm,rms_rotation_deg,max_rotation_deg,verdict,freeze_reason,freeze_time_s,"
    "canal,depth_mm,k_f_N_mm,sensors,seed,duration_s";

std::string variantOptions(const LoopVariant& v) {
  const LoopVariant defaults;
  std::string s;
  if (v.apical_hold != defaults.apical_hold) s += v.apical_hold ? " --apical-hold on" : " --apical-hold off";
  if (v.tooth_feedforward != defaults.tooth_feedforward) {
    s += v.tooth_feedforward ? " --tooth-feedforward on" : " --tooth-feedforward off";
  }
  if (v.loop_on_estimator != defaults.loop_on_estimator) {
    s += v.loop_on_estimator ? " --loop-pose estimator" : " --loop-pose tracker";
  }
  if (v.side_friction_in_chain != defaults.side_friction_in_chain) {
    s += v.side_friction_in_chain ? " --side-friction chain" : " --side-friction rigid";
  }
  if (v.stop_feed_at_file != defaults.stop_feed_at_file) {
    s += v.stop_feed_at_file ? " --stop-feed-at-file on" : " --stop-feed-at-file off";
  }
  if (v.string_cells != defaults.string_cells) {
    s += v.string_cells ? " --string-measurement cells" : " --string-measurement pose";
  }
  if (v.speed_sigmas >= 0) {
    char k[32];
    std::snprintf(k, sizeof k, " --speed-sigmas %g", v.speed_sigmas);
    s += k;
  }
  return s;
}

void LoopVariant::applyTo(firmware::SimRunConfig& c) const {
  c.apical_hold = apical_hold;
  c.tooth_feedforward = tooth_feedforward;
  c.loop_on_estimator = loop_on_estimator;
  c.side_friction_in_chain = side_friction_in_chain;
  c.stop_feed_at_file = stop_feed_at_file;
  c.pose_estimator.measurement =
      string_cells ? control::StringMeasurement::kStringCells : control::StringMeasurement::kPtmPose;
  c.patient_speed_sigmas = speed_sigmas;
}

void writeAlignmentCsv(std::ostream& out, const std::vector<ClosedLoopRun>& runs) {
  out << kAlignmentCsvHeader << "\n";
  for (const ClosedLoopRun& run : runs) {
    const firmware::SimRunConfig& c = run.config;
    const firmware::SimRunResult& r = run.result;
    out << toString(c.scheme) << "," << fixed(c.patient_speed * 1e3, 1);
    for (int i = 0; i < 6; ++i) out << "," << fixed(i < 3 ? r.rms_axis_error[i] * 1e3 : radToDeg(r.rms_axis_error[i]), 4);
    for (int i = 0; i < 6; ++i) out << "," << fixed(i < 3 ? r.mean_abs_wrench[i] : r.mean_abs_wrench[i] * 1e3, 4);
    const double k_f = c.k_f >= 0 ? c.k_f : ControlParameters::published().k_f_x;
    out << "," << fixed(r.rms_translation_error * 1e3, 4) << "," << fixed(r.max_translation_error * 1e3, 4) << ","
        << fixed(radToDeg(r.rms_rotation_error), 4) << "," << fixed(radToDeg(r.max_rotation_error), 4) << ","
        << verdictName(r.verdict) << "," << firmware::toString(r.reason) << "," << fixed(r.freeze_time, 3) << ","
        << (c.canal != nullptr ? c.canal->name : "none") << "," << fixed(c.insertion_depth * 1e3, 1) << ","
        << fixed(k_f * 1e-3, 2) << "," << (c.sensors == firmware::SensorRealism::kIdeal ? "ideal" : "realistic")
        << "," << c.seed << "," << fixed(c.duration, 1) << "\n";
  }
}

void writeAlignmentMarkdown(std::ostream& out, const std::vector<ClosedLoopRun>& runs) {
  out << "| scheme | speed [mm/s] | e_x [mm] | e_y [mm] | e_z [mm] | e_phi [deg] | e_psi [deg] | e_theta [deg] "
         "| \\|f_x\\| [N] | \\|f_y\\| [N] | \\|f_z\\| [N] | \\|tau_x\\| [mN·m] | \\|tau_y\\| [mN·m] | \\|tau_z\\| [mN·m] "
         "| RMS / max [mm] | run |\n";
  out << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const ClosedLoopRun& run : runs) {
    const firmware::SimRunResult& r = run.result;
    out << "| " << toString(run.config.scheme) << " | " << fixed(run.config.patient_speed * 1e3, 1);
    for (int i = 0; i < 6; ++i) out << " | " << fixed(i < 3 ? r.rms_axis_error[i] * 1e3 : radToDeg(r.rms_axis_error[i]), 3);
    for (int i = 0; i < 6; ++i) out << " | " << fixed(i < 3 ? r.mean_abs_wrench[i] : r.mean_abs_wrench[i] * 1e3, 3);
    out << " | " << fixed(r.rms_translation_error * 1e3, 2) << " / " << fixed(r.max_translation_error * 1e3, 2) << " | "
        << freezeCell(r) << " |\n";
  }
}

// ------------------------------------------------------------ params

std::vector<ParamsRun> runParams(const ParamsOptions& o, const Progress& progress) {
  struct Case {
    const char* sweep;
    double k_a, k_f_N_mm, depth_mm;
  };
  std::vector<Case> cases;
  for (const double k_a : {1.60, 1.44, 1.28, 1.12, 0.96, 0.80, 0.64}) cases.push_back({"ka", k_a, 1.0, 12.0});
  for (const double k_f : {0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2}) cases.push_back({"kf", 0.8, k_f, 0.0});
  const double k_f_published = ControlParameters::published().k_f_x * 1e-3;
  for (const double d : {12.0, 9.0, 6.0, 3.0, 0.0}) {
    cases.push_back({"depth", 0.8, 0.0, d});
    cases.push_back({"depth", 0.8, k_f_published, d});
  }
  std::vector<ParamsRun> runs;
  for (const Case& k : cases) {
    firmware::SimRunConfig c;
    c.scenario = firmware::Scenario::kLinearRamp;
    c.scheme = ControlScheme::kAdmittanceFlexibility;
    c.patient_speed = o.ramp_speed;
    c.ramp_start = 1.0;
    c.ramp_duration = o.ramp_duration;
    c.duration = o.duration;
    c.sensors = o.sensors;
    c.seed = o.seed;
    c.canal = sim::findCanalModel("L1");
    c.insertion_depth = k.depth_mm > 0 ? k.depth_mm * 1e-3 : o.touch_depth;
    c.k_a_lateral = k.k_a;
    c.k_f = k.k_f_N_mm * 1e3;
    c.file_section = o.file_section;
    c.side_friction_in_chain = o.side_friction_in_chain;
    ParamsRun p;
    p.sweep = k.sweep;
    p.k_a = k.k_a;
    p.k_f_N_mm = k.k_f_N_mm;
    p.depth_mm = k.depth_mm;
    const std::string label = std::string("params_") + k.sweep + "_ka" + fixed(k.k_a, 2) + "_kf" + fixed(k.k_f_N_mm, 1) +
                              "_d" + fixed(k.depth_mm, 0);
    p.run = runClosedLoop(label, c, tracePath(o.trace_dir, label));
    runs.push_back(p);
    if (progress) {
      progress("[" + std::to_string(runs.size()) + "/" + std::to_string(cases.size()) + "] " + k.sweep + ": k_a " +
               fixed(k.k_a, 2) + ", k_f " + fixed(k.k_f_N_mm, 1) + " N/mm, depth " + fixed(k.depth_mm, 0) +
               " mm: RMS " + fixed(p.run.result.rms_translation_error * 1e3, 3) + " mm, " + freezeCell(p.run.result));
    }
  }
  return runs;
}

const char* const kParamsCsvHeader =
    "sweep,k_a,k_f_N_mm,depth_mm,run_depth_mm,rms_distance_mm,max_distance_mm,rms_rotation_deg,max_rotation_deg,"
    "max_f_x_N,max_f_y_N,verdict,freeze_reason,freeze_time_s,ramp_mm_s,seed";

void writeParamsCsv(std::ostream& out, const std::vector<ParamsRun>& runs) {
  out << kParamsCsvHeader << "\n";
  for (const ParamsRun& p : runs) {
    const firmware::SimRunResult& r = p.run.result;
    out << p.sweep << "," << fixed(p.k_a, 2) << "," << fixed(p.k_f_N_mm, 2) << "," << fixed(p.depth_mm, 1) << ","
        << fixed(p.run.config.insertion_depth * 1e3, 1) << "," << fixed(r.rms_translation_error * 1e3, 4) << ","
        << fixed(r.max_translation_error * 1e3, 4) << "," << fixed(radToDeg(r.rms_rotation_error), 4) << ","
        << fixed(radToDeg(r.max_rotation_error), 4) << "," << fixed(r.max_abs_wrench[0], 4) << ","
        << fixed(r.max_abs_wrench[1], 4) << "," << verdictName(r.verdict) << "," << firmware::toString(r.reason)
        << "," << fixed(r.freeze_time, 3) << "," << fixed(p.run.config.patient_speed * 1e3, 2) << ","
        << p.run.config.seed << "\n";
  }
}

void writeParamsMarkdown(std::ostream& out, const std::vector<ParamsRun>& runs) {
  const char* titles[][2] = {{"ka", "k_a sweep (k_f = 1 N/mm, 12 mm deep)"},
                             {"kf", "k_f sweep (k_a = 0.8, depth 0)"},
                             {"depth", "insertion depth, without (k_f = 0) and with the compensator"}};
  for (const auto& t : titles) {
    out << "### " << t[1] << "\n\n";
    out << "| k_a | k_f [N/mm] | depth [mm] | RMS distance [mm] | max distance [mm] | RMS rotation [deg] | max "
           "\\|f_x\\| [N] | run |\n|---:|---:|---:|---:|---:|---:|---:|---|\n";
    for (const ParamsRun& p : runs) {
      if (p.sweep != t[0]) continue;
      const firmware::SimRunResult& r = p.run.result;
      out << "| " << fixed(p.k_a, 2) << " | " << fixed(p.k_f_N_mm, 1) << " | " << fixed(p.depth_mm, 0) << " | "
          << fixed(r.rms_translation_error * 1e3, 3) << " | " << fixed(r.max_translation_error * 1e3, 3) << " | "
          << fixed(radToDeg(r.rms_rotation_error), 2) << " | " << fixed(r.max_abs_wrench[0], 3) << " | "
          << freezeCell(r) << " |\n";
    }
    out << "\n";
  }
}

// ------------------------------------------------------------ preclinical

namespace {

// The published sequences (SPEC 11.4): SX first for the coronal part (to
// two thirds of the canal length), then the shapers S1 and S2 and the
// finishers to the working length.
const char* const kAcrylicFiles[] = {"SX", "S1", "S2"};
const char* const kResinFiles[] = {"SX", "S1", "S2", "F1", "F2", "F3"};
const char* const kPreclinicalModels[] = {"A1", "A2", "A3", "A4", "A5", "B1", "B2", "B3", "B4", "B5"};

// One model's treatment as the pre-clinical evaluation runs it, with the
// files named in `files` (space-separated); the caller sets the patient.
firmware::SimRunConfig treatmentConfig(const char* model, const PreclinicalOptions& o, std::string& files, int& file_count) {
  const bool acrylic = model[0] == 'A';
  firmware::SimRunConfig c;
  c.procedure = true;
  c.scenario = firmware::Scenario::kAlignmentCircle;
  c.patient_speed = o.speed;
  c.canal = sim::findCanalModel(model);
  c.insertion_depth = o.start_depth;
  c.k_f = o.k_f;
  c.seed = o.seed;
  c.sensors = o.sensors;
  c.duration = o.max_duration;
  c.torque_prediction_horizon = o.torque_prediction_horizon;
  c.patient_speed_tolerance = o.patient_speed_tolerance;
  c.file_fracture_check = o.file_fracture_check;
  c.fracture_loaded_torque = o.fracture_loaded_torque;
  c.freeze_yield = o.freeze_yield;
  o.variant.applyTo(c);
  c.file_section = o.file_section;
  file_count = acrylic ? 3 : 6;
  files.clear();
  for (int i = 0; i < file_count; ++i) {
    const char* name = acrylic ? kAcrylicFiles[i] : kResinFiles[i];
    c.dentist.files[static_cast<std::size_t>(i)] = sim::findFileSize(name);
    files += (i > 0 ? " " : "") + std::string(name);
  }
  c.dentist.file_count = file_count;
  return c;
}

// Success (no fracture, no ledge, no FREEZE, every file to its working
// length, the treatment ended) and every event of the run in time order:
// ledge, FREEZE, fracture (a fracture after the FREEZE: the jaw moving on
// against the halted arm).
bool treatmentSucceeded(const firmware::SimRunResult& r, int file_count) {
  return !r.file_fractured && !r.ledge && r.verdict != firmware::Verdict::kFreeze && r.apex_signals == file_count &&
         r.treatment_ended_at >= 0;
}

std::string treatmentOutcome(const firmware::SimRunResult& r) {
  struct Event {
    double t;
    std::string text;
  };
  std::vector<Event> events;
  if (r.ledge) events.push_back({r.ledge_time, "ledge at " + fixed(r.ledge_time, 1) + " s"});
  if (r.verdict == firmware::Verdict::kFreeze) {
    events.push_back({r.freeze_time, std::string("FREEZE at ") + fixed(r.freeze_time, 1) + " s (" +
                                         firmware::toString(r.reason) + ")"});
  }
  if (r.file_fractured) {
    events.push_back({r.fracture_time, "file fractured at " + fixed(r.fracture_time, 1) + " s" +
                                           (r.freeze_time >= 0 && r.fracture_time > r.freeze_time ? ", after the FREEZE" : "")});
  }
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
  std::string outcome;
  for (const Event& e : events) outcome += (outcome.empty() ? "" : "; ") + e.text;
  if (events.empty()) {
    outcome = r.treatment_ended_at >= 0 ? "treatment ended at " + fixed(r.treatment_ended_at, 1) + " s"
                                        : "still " + std::string(fsm::toString(r.final_state)) + " at the time limit";
  }
  return outcome;
}

}  // namespace

std::vector<PreclinicalRow> runPreclinical(const PreclinicalOptions& o, const Progress& progress) {
  std::vector<PreclinicalRow> rows;
  int k = 0;
  for (const char* m : kPreclinicalModels) {
    PreclinicalRow row;
    row.model = m;
    const firmware::SimRunConfig c = treatmentConfig(m, o, row.files, row.file_count);
    const std::string label = std::string("preclinical_") + m;
    row.run = runClosedLoop(label, c, tracePath(o.trace_dir, label));
    const firmware::SimRunResult& r = row.run.result;
    row.success = treatmentSucceeded(r, row.file_count);
    row.outcome = treatmentOutcome(r);
    rows.push_back(row);
    ++k;
    if (progress) {
      progress("[" + std::to_string(k) + "/10] " + row.model + " (" + row.files + "): " +
               std::to_string(r.apex_signals) + "/" + std::to_string(row.file_count) + " files to their working length, " +
               row.outcome);
    }
  }
  return rows;
}

std::vector<FileStiffnessRow> fileStiffness() {
  const ControlParameters p = ControlParameters::published();
  const double gain_per_stiffness = p.admittance[0].k_a / p.admittance[0].b_a * p.outer_period;
  std::vector<FileStiffnessRow> rows;
  for (int f = 0; f < sim::fileSizeCount(); ++f) {
    const sim::FileSize& size = sim::fileSizeAt(f);
    sim::EndoFile spec, tapered;
    spec.size = tapered.size = &size;
    tapered.bending_diameter = 0.0;
    const sim::FileBending b_spec(spec), b_tapered(tapered);
    for (int depth = 0; depth <= 12; ++depth) {
      const int e = sim::FileBending::kStations - 1 - depth;  // station e at s = (e + 1) mm, the tip at 16 mm
      FileStiffnessRow r;
      r.file = size.name;
      r.depth_mm = depth;
      r.entrance_diameter_mm = 2e3 * tapered.radiusAt(tapered.working_length * (e + 1) / sim::FileBending::kStations);
      r.k_spec_N_m = 1.0 / b_spec.compliance(e, e);
      r.k_tapered_N_m = 1.0 / b_tapered.compliance(e, e);
      r.loop_gain_spec = gain_per_stiffness * r.k_spec_N_m;
      r.loop_gain_tapered = gain_per_stiffness * r.k_tapered_N_m;
      rows.push_back(r);
    }
  }
  return rows;
}

const char* const kFileStiffnessCsvHeader =
    "file,depth_mm,entrance_diameter_mm,k_spec_N_m,k_tapered_N_m,loop_gain_spec,loop_gain_tapered";

void writeFileStiffnessCsv(std::ostream& out, const std::vector<FileStiffnessRow>& rows) {
  out << kFileStiffnessCsvHeader << "\n";
  for (const FileStiffnessRow& r : rows) {
    out << r.file << "," << r.depth_mm << "," << fixed(r.entrance_diameter_mm, 3) << "," << fixed(r.k_spec_N_m, 1) << ","
        << fixed(r.k_tapered_N_m, 1) << "," << fixed(r.loop_gain_spec, 3) << "," << fixed(r.loop_gain_tapered, 3) << "\n";
  }
}

void writeFileStiffnessMarkdown(std::ostream& out, const std::vector<FileStiffnessRow>& rows) {
  // One row per depth, a column pair per file: k [N/m] (loop gain).
  std::vector<std::string> files;
  for (const FileStiffnessRow& r : rows) {
    if (std::find(files.begin(), files.end(), r.file) == files.end()) files.push_back(r.file);
  }
  out << "| depth [mm] | SPEC 6 uniform 0.6 mm |";
  for (const std::string& f : files) out << " " << f << " tapered |";
  out << "\n|---:|---:|";
  for (std::size_t i = 0; i < files.size(); ++i) out << "---:|";
  out << "\n";
  for (int depth = 0; depth <= 12; ++depth) {
    bool first = true;
    for (const std::string& f : files) {
      for (const FileStiffnessRow& r : rows) {
        if (r.file != f || r.depth_mm != depth) continue;
        if (first) {
          out << "| " << depth << " | " << fixed(r.k_spec_N_m, 0) << " (" << fixed(r.loop_gain_spec, 2) << ") |";
          first = false;
        }
        out << " " << fixed(r.k_tapered_N_m, 0) << " (" << fixed(r.loop_gain_tapered, 2) << ") |";
      }
    }
    out << "\n";
  }
}

const char* const kPreclinicalCsvHeader =
    "model,success,volume_before_mm3,volume_after_mm3,enlargement_ratio,length_before_mm,length_after_mm,duration_s,"
    "max_apical_force_N,max_axial_torque_mNm,reverse_events,files,files_to_apex,outcome,k_f_N_mm,speed_mm_s,seed,"
    "path_offset_rms_mm,path_offset_max_mm,path_tilt_rms_deg,path_tilt_max_deg,file_fractured,ledge,"
    "max_s3_speed_mm_s,max_s3_angular_speed_deg_s";

void writePreclinicalCsv(std::ostream& out, const std::vector<PreclinicalRow>& rows) {
  out << kPreclinicalCsvHeader << "\n";
  for (const PreclinicalRow& p : rows) {
    const firmware::SimRunResult& r = p.run.result;
    const double duration = r.treatment_ended_at >= 0 ? r.treatment_ended_at
                            : r.freeze_time >= 0      ? r.freeze_time
                                                      : static_cast<double>(r.ticks) / p.run.config.inner_rate_hz;
    out << p.model << "," << (p.success ? 1 : 0) << "," << fixed(r.canal_volume_before * 1e9, 4) << ","
        << fixed(r.canal_volume_after * 1e9, 4) << "," << fixed(r.canal_volume_after / r.canal_volume_before, 4) << ","
        << fixed(p.run.config.canal->length_mm, 2) << "," << fixed(r.max_true_depth * 1e3, 2) << ","
        << fixed(duration, 2) << "," << fixed(r.max_apical_force, 3) << ","
        << fixed(r.max_abs_cutting_torque * 1e3, 3) << "," << r.reverse_events << "," << p.files << ","
        << r.apex_signals << ",\"" << p.outcome << "\"," << fixed(p.run.config.k_f * 1e-3, 2) << ","
        << fixed(p.run.config.patient_speed * 1e3, 1) << "," << p.run.config.seed << ","
        << fixed(r.rms_path_offset * 1e3, 4) << "," << fixed(r.max_path_offset * 1e3, 4) << ","
        << fixed(radToDeg(r.rms_path_tilt), 3) << "," << fixed(radToDeg(r.max_path_tilt), 3) << ","
        << (r.file_fractured ? 1 : 0) << "," << (r.ledge ? 1 : 0) << ","
        << fixed(r.max_patient_speed_estimate * 1e3, 3) << ","
        << fixed(radToDeg(r.max_patient_angular_speed_estimate), 3) << "\n";
  }
}

void writePreclinicalMarkdown(std::ostream& out, const std::vector<PreclinicalRow>& rows) {
  out << "| model | files | success | fracture | ledge | volume before / after [mm³] | enlargement | length / instrumented [mm] | "
         "duration [s] | max apical force [N] | max axial torque [mN·m] | Reverse events | files to their working length | "
         "alignment RMS / max [mm] | max tilt [deg] | outcome |\n|---|---|---|---|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const PreclinicalRow& p : rows) {
    const firmware::SimRunResult& r = p.run.result;
    out << "| " << p.model << " | " << p.files << " | " << (p.success ? "yes" : "no") << " | "
        << (r.file_fractured ? "yes" : "no") << " | " << (r.ledge ? "yes" : "no") << " | " << fixed(r.canal_volume_before * 1e9, 3) << " / " << fixed(r.canal_volume_after * 1e9, 3) << " | "
        << fixed(r.canal_volume_after / r.canal_volume_before, 3) << " | " << fixed(p.run.config.canal->length_mm, 2)
        << " / " << fixed(r.max_true_depth * 1e3, 2) << " | "
        << fixed(r.treatment_ended_at >= 0 ? r.treatment_ended_at
                 : r.freeze_time >= 0      ? r.freeze_time
                                           : static_cast<double>(r.ticks) / p.run.config.inner_rate_hz,
                 1)
        << " | "
        << fixed(r.max_apical_force, 2) << " | " << fixed(r.max_abs_cutting_torque * 1e3, 2) << " | "
        << r.reverse_events << " | " << r.apex_signals << "/" << p.file_count << " | "
        << fixed(r.rms_path_offset * 1e3, 3) << " / " << fixed(r.max_path_offset * 1e3, 3) << " | "
        << fixed(radToDeg(r.max_path_tilt), 2) << " | " << p.outcome << " |\n";
  }
}

// ------------------------------------------------------------ faults

std::vector<FaultRow> runFaultCampaign(const FaultCampaignOptions& o, const Progress& progress) {
  sim::Xorshift64Star rng(o.seed * 0x9E3779B97F4A7C15ULL + 0x2545F4914F6CDD1DULL);
  auto uniform = [&rng]() { return 0.5 * (rng.uniformSigned() + 1.0); };
  const char* scenarios[] = {"free-air", "canal-B3", "static-A1"};
  std::vector<FaultRow> rows;
  rows.reserve(static_cast<std::size_t>(o.count));
  for (int k = 0; k < o.count; ++k) {
    FaultRow row;
    row.index = k;
    row.fault = static_cast<firmware::FaultClass>(1 + k % (firmware::kFaultClassCount - 1));
    const int sc = static_cast<int>(uniform() * 3) % 3;
    row.scenario = scenarios[sc];
    row.at = 2.0 + 4.0 * uniform();
    const int channels = firmware::faultChannelCount(row.fault);
    row.channel = static_cast<int>(uniform() * channels) % channels;
    firmware::SimRunConfig c;
    c.scheme = ControlScheme::kHybrid;
    c.k_f = 0.0;  // the configuration that holds in the canal (docs/experiments/README.md)
    c.sensors = o.sensors;
    c.seed = o.seed + static_cast<std::uint32_t>(k);
    c.duration = row.at + o.run_after;
    c.fault = {row.fault, row.at, row.channel};
    c.torque_prediction_horizon = o.torque_prediction_horizon;
    c.file_fracture_check = o.file_fracture_check;
    c.fracture_loaded_torque = o.fracture_loaded_torque;
    c.ptm_consistency_check = o.ptm_consistency_check;
    c.freeze_yield = o.freeze_yield;
    o.variant.applyTo(c);
    const bool in_procedure =
        row.fault == firmware::FaultClass::kCanalObstruction || row.fault == firmware::FaultClass::kFileFracture;
    if (in_procedure) {
      // Only a turning file meets an obstruction or breaks: a procedure with
      // the F1 file started 7 mm deep in A1, the patient still; the fault
      // takes effect when the file next cuts forward.
      row.scenario = "procedure-A1";
      c.procedure = true;
      c.canal = sim::findCanalModel("A1");
      c.file_size = sim::findFileSize("F1");
      c.insertion_depth = 7e-3;
      c.scenario = firmware::Scenario::kStatic;
      row.at = 1.0 + 0.75 * (row.at - 2.0);  // 1-4 s: while the file cuts (C&S from about 0.9 to 5 s)
      c.fault.at = row.at;
      c.duration = row.at + o.run_after + 1.5;
    } else if (sc == 1) {
      c.canal = sim::findCanalModel("B3");
    } else if (sc == 2) {
      c.canal = sim::findCanalModel("A1");
      c.insertion_depth = 4e-3;
      c.scenario = firmware::Scenario::kStatic;
    }
    if (o.only >= 0 && k != o.only) continue;  // its draws are made: the next fault's are the campaign's
    const std::string label = "fault_" + std::to_string(k);
    const firmware::SimRunResult r = o.only >= 0 && !o.trace_dir.empty()
                                         ? runClosedLoop(label, c, tracePath(o.trace_dir, label)).result
                                         : firmware::runSimulation(c);
    const double onset = r.fault_onset >= 0 ? r.fault_onset : row.at;
    const bool applied = !in_procedure || r.fault_onset >= 0;
    row.took_effect = applied;
    row.false_alarm = r.first_non_ok >= 0 && r.first_non_ok < onset;
    double handled_at = r.first_non_ok >= onset ? r.first_non_ok : -1.0;
    row.reason = r.first_non_ok >= 0 ? firmware::toString(r.first_non_ok_reason) : "none";
    if (row.fault == firmware::FaultClass::kCanalObstruction) {
      // The procedure answers a torque first: a Reverse (or an override)
      // from the state machine counts as the safe reaction too.
      const firmware::SafeReaction safe = firmware::firstSafeReaction(r, onset);
      handled_at = safe.t;
      if (safe.t >= 0) row.reason = reactionName(safe);
      row.obstruction_base_torque = r.obstruction_base_torque;
      row.obstruction_torque_at_release = r.obstruction_torque_at_release;
      if (r.fault_onset >= 0 && r.obstruction_released_at >= 0) {
        row.obstruction_released_after = r.obstruction_released_at - r.fault_onset;
      }
    }
    row.detected = applied && !row.false_alarm && handled_at >= onset;
    if (row.detected) row.latency_ticks = std::round((handled_at - onset) * c.inner_rate_hz);
    row.s2_violated = firmware::s2ExceededInTruth(r);
    row.peak_torque = r.max_true_axial_torque;
    row.peak_apical_force = r.max_apical_force;
    row.error_until_non_ok = r.max_error_until_non_ok;
    row.apical_force_until_non_ok = r.max_apical_force_until_non_ok;
    row.stuck_travel_half_second = r.stuck_travel_half_second;
    row.stuck_travel_until_non_ok = r.stuck_travel_until_non_ok;
    row.stuck_error_growth = r.stuck_error_growth_until_non_ok;
    row.stuck_error_growth_half_second = r.stuck_error_growth_half_second;
    row.detected_within_half_second = row.detected && handled_at - onset <= 0.5 + 1e-9;
    row.final_verdict = firmware::toString(r.verdict);
    rows.push_back(row);
    if (progress && o.only < 0 && ((k + 1) % std::max(1, o.count / 20) == 0 || k + 1 == o.count)) {
      int detected = 0;
      for (const FaultRow& f : rows) detected += f.detected ? 1 : 0;
      const int bar = static_cast<int>(40.0 * (k + 1) / o.count);
      progress("[" + std::string(static_cast<std::size_t>(bar), '#') + std::string(static_cast<std::size_t>(40 - bar), '.') +
               "] " + std::to_string(k + 1) + "/" + std::to_string(o.count) + " faults, " + std::to_string(detected) +
               " detected");
    }
  }
  return rows;
}


// ------------------------------------------------------------ obstruction

namespace {

firmware::SimRunConfig obstructionRun(const ObstructionOptions& o, std::uint32_t seed, double at, double rate,
                                      double prediction_horizon) {
  firmware::SimRunConfig c;
  c.scheme = ControlScheme::kHybrid;
  c.k_f = 0.0;
  c.sensors = o.sensors;
  c.seed = seed;
  c.procedure = true;
  c.canal = sim::findCanalModel("A1");
  c.file_size = sim::findFileSize("F1");
  c.insertion_depth = 7e-3;
  c.scenario = firmware::Scenario::kStatic;
  c.fault = {firmware::FaultClass::kCanalObstruction, at, 0, rate};
  c.duration = at + 3.0;
  c.torque_prediction_horizon = prediction_horizon;
  o.variant.applyTo(c);
  return c;
}

}  // namespace

std::vector<ObstructionRow> runObstructionStudy(const ObstructionOptions& o, const Progress& progress) {
  std::vector<ObstructionRow> rows;
  const int total = static_cast<int>(o.prediction_horizons.size() * o.rates_mNm_per_ms.size()) * o.runs_per_rate;
  rows.reserve(static_cast<std::size_t>(total));
  for (const double horizon : o.prediction_horizons) {
    // The same seeds and injection times under each trigger.
    sim::Xorshift64Star rng(o.seed * 0x9E3779B97F4A7C15ULL + 0x7F4A7C159E3779B9ULL);
    std::uint32_t run = 0;
    for (const double rate : o.rates_mNm_per_ms) {
      for (int k = 0; k < o.runs_per_rate; ++k) {
        ObstructionRow row;
        row.prediction_horizon = horizon;
        row.rate_mNm_per_ms = rate;
        row.armed_at = 1.0 + 1.5 * (rng.uniformSigned() + 1.0);  // 1-4 s: while the file cuts
        const firmware::SimRunConfig c =
            obstructionRun(o, o.seed + run++, row.armed_at, rate, horizon);  // mN*m/ms = N*m/s
        const firmware::SimRunResult r = firmware::runSimulation(c);
        row.onset = r.fault_onset;
        row.base_torque = r.obstruction_base_torque;
        if (row.onset >= 0) {
          const firmware::SafeReaction safe = firmware::firstSafeReaction(r, row.onset);
          row.reaction = safe.t >= 0 ? safe.t - row.onset : -1.0;
          row.reaction_name = reactionName(safe);
          row.released = r.obstruction_released_at >= 0 ? r.obstruction_released_at - row.onset : -1.0;
          row.obstruction_torque_at_release = r.obstruction_torque_at_release;
        }
        row.peak_torque = r.max_true_axial_torque;
        row.peak_apical_force = r.max_apical_force;
        row.s2_violated = firmware::s2ExceededInTruth(r);
        rows.push_back(row);
        if (progress && (rows.size() % 40 == 0 || static_cast<int>(rows.size()) == total)) {
          progress("obstruction: " + std::to_string(rows.size()) + "/" + std::to_string(total) + " runs");
        }
      }
    }
  }
  return rows;
}

const char* const kObstructionCsvHeader =
    "prediction_horizon_ms,rate_mNm_per_ms,armed_at_s,onset_s,base_torque_mNm,reaction_ms,reaction,released_ms,"
    "obstruction_torque_at_release_mNm,peak_torque_mNm,peak_apical_force_N,s2_violated_in_truth";

void writeObstructionCsv(std::ostream& out, const std::vector<ObstructionRow>& rows) {
  out << kObstructionCsvHeader << "\n";
  for (const ObstructionRow& r : rows) {
    out << fixed(r.prediction_horizon * 1e3, 0) << "," << fixed(r.rate_mNm_per_ms, 3) << "," << fixed(r.armed_at, 3) << "," << fixed(r.onset, 3) << ","
        << fixed(r.base_torque * 1e3, 2) << "," << fixed(r.reaction >= 0 ? r.reaction * 1e3 : -1.0, 0) << ","
        << r.reaction_name << "," << fixed(r.released >= 0 ? r.released * 1e3 : -1.0, 0) << ","
        << fixed(r.obstruction_torque_at_release * 1e3, 2) << "," << fixed(r.peak_torque * 1e3, 2) << ","
        << fixed(r.peak_apical_force, 2) << "," << (r.s2_violated ? 1 : 0) << "\n";
  }
}

void writeObstructionMarkdown(std::ostream& out, const std::vector<ObstructionRow>& rows) {
  out << "| Reverse trigger | ramp [mN·m/ms] | runs | engaged | cutting torque at onset [mN·m] | reaction after onset, mean / max [ms] | "
         "let go after onset, mean / max [ms] | peak torque, mean / max [mN·m] | excess over 12 mN·m, max [mN·m] | "
         "S2 exceeded |\n|---|---:|---:|---:|---|---|---|---|---:|---:|\n";
  std::vector<std::pair<double, double>> groups;  // (horizon, rate) in the rows' order
  for (const ObstructionRow& r : rows) {
    const std::pair<double, double> g{r.prediction_horizon, r.rate_mNm_per_ms};
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  }
  for (const auto& [horizon, rate] : groups) {
    int n = 0, engaged = 0, s2 = 0, reacted = 0, released = 0;
    double base_min = 1e9, base_max = 0, react_sum = 0, react_max = 0, rel_sum = 0, rel_max = 0, peak_sum = 0,
           peak_max = 0;
    for (const ObstructionRow& r : rows) {
      if (r.rate_mNm_per_ms != rate || r.prediction_horizon != horizon) continue;
      ++n;
      s2 += r.s2_violated ? 1 : 0;
      peak_sum += r.peak_torque;
      peak_max = std::fmax(peak_max, r.peak_torque);
      if (r.onset < 0) continue;
      ++engaged;
      base_min = std::fmin(base_min, r.base_torque);
      base_max = std::fmax(base_max, r.base_torque);
      if (r.reaction >= 0) {
        ++reacted;
        react_sum += r.reaction;
        react_max = std::fmax(react_max, r.reaction);
      }
      if (r.released >= 0) {
        ++released;
        rel_sum += r.released;
        rel_max = std::fmax(rel_max, r.released);
      }
    }
    auto ms = [](double sum, int count, double mx) {
      return count > 0 ? fixed(sum / count * 1e3, 0) + " / " + fixed(mx * 1e3, 0) : std::string("—");
    };
    const std::string trigger =
        horizon > 0.0 ? "threshold + predictive (" + fixed(horizon * 1e3, 0) + " ms)" : std::string("threshold");
    out << "| " << trigger << " | " << fixed(rate, 2) << " | " << n << " | " << engaged << " | "
        << (engaged > 0 ? fixed(base_min * 1e3, 2) + "–" + fixed(base_max * 1e3, 2) : std::string("—")) << " | "
        << ms(react_sum, reacted, react_max) << " | " << ms(rel_sum, released, rel_max) << " | "
        << fixed(n > 0 ? peak_sum / n * 1e3 : 0.0, 2) << " / " << fixed(peak_max * 1e3, 2) << " | "
        << fixed(std::fmax(0.0, peak_max * 1e3 - 12.0), 2) << " | " << s2 << " |\n";
  }
}

const char* const kFaultCsvHeader =
    "index,class,scenario,injected_at_s,channel,false_alarm_before,detected,ticks_to_safe_verdict,reason,"
    "s2_violated_in_truth,peak_axial_torque_mNm,peak_apical_force_N,final_verdict,obstruction_ramp_mNm_per_ms,took_effect,"
    "fracture_load_mNm,max_true_error_until_non_ok_mm,max_apical_force_until_non_ok_N,stuck_travel_half_second_mm,"
    "stuck_travel_until_non_ok_mm,stuck_error_growth_until_non_ok_mm,stuck_error_growth_half_second_mm,"
    "obstruction_base_torque_mNm,obstruction_torque_at_release_mNm,obstruction_released_ms";

void writeFaultCsv(std::ostream& out, const std::vector<FaultRow>& rows) {
  out << kFaultCsvHeader << "\n";
  for (const FaultRow& f : rows) {
    out << f.index << "," << firmware::toString(f.fault) << "," << f.scenario << "," << fixed(f.at, 3) << ","
        << f.channel << "," << (f.false_alarm ? 1 : 0) << "," << (f.detected ? 1 : 0) << "," << fixed(f.latency_ticks, 0)
        << "," << f.reason << "," << (f.s2_violated ? 1 : 0) << "," << fixed(f.peak_torque * 1e3, 2) << ","
        << fixed(f.peak_apical_force, 2) << "," << f.final_verdict << ","
        << fixed(f.fault == firmware::FaultClass::kCanalObstruction ? firmware::obstructionRamp(f.channel) : 0.0, 2)
        << "," << (f.took_effect ? 1 : 0) << ","
        << fixed(f.fault == firmware::FaultClass::kFileFracture ? firmware::fractureLoad(f.channel) * 1e3 : 0.0, 1) << ","
        << fixed(f.error_until_non_ok * 1e3, 3) << ","
        << fixed(f.apical_force_until_non_ok, 2) << "," << fixed(f.stuck_travel_half_second * 1e3, 3) << ","
        << fixed(f.stuck_travel_until_non_ok * 1e3, 3) << "," << fixed(f.stuck_error_growth * 1e3, 3) << ","
        << fixed(f.stuck_error_growth_half_second * 1e3, 3) << "," << fixed(f.obstruction_base_torque * 1e3, 2) << ","
        << fixed(f.obstruction_torque_at_release * 1e3, 2) << ","
        << fixed(f.obstruction_released_after >= 0 ? f.obstruction_released_after * 1e3 : -1.0, 0) << "\n";
  }
}

void writeFaultRerunsMarkdown(std::ostream& out, const std::vector<FaultRow>& rows, const std::string& command) {
  bool any = false;
  for (const FaultRow& f : rows) {
    if (!f.s2_violated) continue;
    if (!any) {
      out << "\nThe runs that exceeded S2 in the plant's truth, each with the command that reruns it alone and "
             "writes its per-tick trace (DIR/traces/fault_K.csv):\n\n";
      any = true;
    }
    out << "- #" << f.index << " " << firmware::toString(f.fault) << " (" << f.scenario;
    if (f.fault == firmware::FaultClass::kCanalObstruction) {
      out << ", a ramp of " << fixed(firmware::obstructionRamp(f.channel), 2) << " mN·m per ms";
    }
    out << "): true axial torque up to " << fixed(f.peak_torque * 1e3, 2) << " mN·m, true apical force up to "
        << fixed(f.peak_apical_force, 2) << " N. `" << command << " --only " << f.index << "`\n";
  }
}

void writeFaultSummaryMarkdown(std::ostream& out, const std::vector<FaultRow>& rows) {
  out << "| class | faults | took effect | detected | false alarm before | missed | ticks to the safe verdict (mean / max) | "
         "reasons | S2 exceeded in truth |\n|---|---:|---:|---:|---:|---:|---|---|---:|\n";
  int total = 0, total_detected = 0, total_s2 = 0;
  for (int c = 1; c < firmware::kFaultClassCount; ++c) {
    const auto cls = static_cast<firmware::FaultClass>(c);
    int n = 0, det = 0, fa = 0, s2 = 0, took = 0;
    double sum = 0, mx = 0;
    std::vector<std::string> reasons;
    for (const FaultRow& f : rows) {
      if (f.fault != cls) continue;
      ++n;
      took += f.took_effect ? 1 : 0;
      fa += f.false_alarm ? 1 : 0;
      s2 += f.s2_violated ? 1 : 0;
      if (f.detected) {
        ++det;
        sum += f.latency_ticks;
        mx = std::fmax(mx, f.latency_ticks);
        if (std::find(reasons.begin(), reasons.end(), f.reason) == reasons.end()) reasons.push_back(f.reason);
      }
    }
    if (n == 0) continue;
    total += n;
    total_detected += det;
    total_s2 += s2;
    std::string rs;
    for (const std::string& r : reasons) {
      if (!rs.empty()) rs.append(", ");
      rs.append(r);
    }
    out << "| " << firmware::toString(cls) << " | " << n << " | " << took << " | " << det << " | " << fa << " | " << (took - det - fa)
        << " | " << (det > 0 ? fixed(sum / det, 1) + " / " + fixed(mx, 0) : std::string("-")) << " | " << rs << " | "
        << s2 << " |\n";
  }
  out << "| all | " << total << " | | " << total_detected << " | | | | | " << total_s2 << " |\n";
  // Stuck pots by how far the string's true length moved in the first 0.5 s.
  bool stuck = false;
  for (const FaultRow& f : rows) stuck = stuck || f.fault == firmware::FaultClass::kPotStuck;
  if (stuck) {
    out << "\nStuck pots by how far the string's true length moved from where it stuck within 0.5 s of the injection "
           "(the pots read in steps of 0.2 mm: below one step a stuck pot reads what a healthy one could, below two "
           "what a healthy one may; docs/pose-estimator.md). Until the first verdict other than OK, or the run's end: "
           "the string's travel, how far the true tooth-in-file position moved from the injection's, the true apical "
           "force:\n\n"
           "| travel in 0.5 s [mm] | stuck pots | detected within 0.5 s | detected within the run | true position "
           "change in 0.5 s or until detected, max [mm] | travel until detected, max [mm] | true position change until then, max [mm] | "
           "apical force until then, max [N] | S2 exceeded in truth |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    const double edges[] = {0.0, 0.2e-3, 0.4e-3, 1.0e-3, INFINITY};
    const char* names[] = {"below 0.2", "0.2 to 0.4", "0.4 to 1.0", "1.0 or more"};
    for (int b = 0; b < 4; ++b) {
      int n = 0, half = 0, det = 0, s2 = 0;
      double travel = 0, error = 0, force = 0, early = 0;
      for (const FaultRow& f : rows) {
        if (f.fault != firmware::FaultClass::kPotStuck || !(f.stuck_travel_half_second >= edges[b]) ||
            !(f.stuck_travel_half_second < edges[b + 1])) {
          continue;
        }
        ++n;
        half += f.detected_within_half_second ? 1 : 0;
        det += f.detected ? 1 : 0;
        s2 += f.s2_violated ? 1 : 0;
        travel = std::fmax(travel, f.stuck_travel_until_non_ok);
        error = std::fmax(error, f.stuck_error_growth);
        early = std::fmax(early, f.stuck_error_growth_half_second);
        force = std::fmax(force, f.apical_force_until_non_ok);
      }
      out << "| " << names[b] << " | " << n << " | " << half << " | " << det << " | " << fixed(early * 1e3, 2) << " | "
          << fixed(travel * 1e3, 2) << " | "
          << fixed(error * 1e3, 2) << " | " << fixed(force, 2) << " | " << s2 << " |\n";
    }
  }
  // The fractures by the load they broke under (firmware::fractureLoad).
  bool fractures = false;
  for (const FaultRow& f : rows) fractures = fractures || f.fault == firmware::FaultClass::kFileFracture;
  if (fractures) {
    const fsm::SupervisorConfig d;
    out << "\nFile fractures by the least cutting torque they broke under (docs/fracture.md: with its fracture check on, "
           "the supervisor looks for a collapse from a cutting file loaded with at least "
        << fixed(d.fracture_loaded_torque * 1e3, 1) << " mN·m (by default) and " << fixed(d.fracture_loaded_push, 2)
        << " N):\n\n"
           "| load [mN·m] | fractures | broke within the run | detected | ticks to FREEZE (max) | S2 exceeded in truth |\n"
           "|---:|---:|---:|---:|---:|---:|\n";
    for (int ch = 0; ch < 6; ++ch) {
      int n = 0, took = 0, det = 0, s2 = 0;
      double mx = 0;
      for (const FaultRow& f : rows) {
        if (f.fault != firmware::FaultClass::kFileFracture || f.channel != ch) continue;
        ++n;
        took += f.took_effect ? 1 : 0;
        s2 += f.s2_violated ? 1 : 0;
        if (f.detected) {
          ++det;
          mx = std::fmax(mx, f.latency_ticks);
        }
      }
      out << "| " << fixed(firmware::fractureLoad(ch) * 1e3, 1) << " | " << n << " | " << took << " | " << det << " | "
          << (det > 0 ? fixed(mx, 0) : std::string("-")) << " | " << s2 << " |\n";
    }
  }
  // The obstructions by ramp (the channel's, firmware::obstructionRamp).
  bool any = false;
  for (const FaultRow& f : rows) any = any || f.fault == firmware::FaultClass::kCanalObstruction;
  if (!any) return;
  out << "\nCanal obstructions by torque ramp (docs/obstruction.md derives the fastest ramp the Reverse stops below "
         "S2: 0.12 mN·m per ms on the torque threshold, whatever the cutting torque does beside the ramp; 0.23 with the "
         "predictive trigger, the default, while the cutting torque does not fall):\n\n"
         "| ramp [mN·m/ms] | obstructions | S2 exceeded in truth | peak axial torque, max [mN·m] | "
         "excess over 12 mN·m, max [mN·m] | peak apical force, max [N] |\n|---:|---:|---:|---:|---:|---:|\n";
  for (int ch = 0; ch < firmware::kObstructionRampCount; ++ch) {
    int n = 0, s2 = 0;
    double peak = 0, force = 0;
    for (const FaultRow& f : rows) {
      if (f.fault != firmware::FaultClass::kCanalObstruction || f.channel != ch) continue;
      ++n;
      s2 += f.s2_violated ? 1 : 0;
      peak = std::fmax(peak, f.peak_torque);
      force = std::fmax(force, f.peak_apical_force);
    }
    out << "| " << fixed(firmware::obstructionRamp(ch), 2) << " | " << n << " | " << s2 << " | " << fixed(peak * 1e3, 2)
        << " | " << fixed(std::fmax(0.0, peak * 1e3 - 12.0), 2) << " | " << fixed(force, 2) << " |\n";
  }
}

// ------------------------------------------------------------ ptm-accuracy

namespace {

struct AnchorMotion {
  const char* name;
  double duration;                                   // s
  std::function<Transform(const Transform&, double)> pose;  // (nominal T_B_A, t) -> T_B_A
};

// 0 -> +a -> -a -> 0 at constant speed v.
double triangle(double t, double a, double v) {
  const double q = a / v;  // time for one amplitude
  if (t < q) return v * t;
  if (t < 3 * q) return a - v * (t - q);
  return -a + v * std::fmin(t - 3 * q, q);
}

std::vector<AnchorMotion> anchorMotions() {
  const double v = 2.5e-3, a = 7.5e-3;
  const double T_stroke = 4 * a / v;
  const S1Workspace ws;
  const double r_h = 0.5 * ws.diameter, turns = 2.0;
  const double loop = 2 * kPi * r_h * turns;
  const double T_helix = std::hypot(loop, ws.height) / v;
  const double amp = degToRad(6.0), w = 2 * kPi / 15.0, T_sin = 30.0;
  auto sinus = [amp, w](double t) { return amp * std::sin(w * t); };
  return {
      {"stroke_x", T_stroke, [=](const Transform& N, double t) {
         const double d = triangle(t, a, v);
         return s1WorkspacePose(N, 0, std::fabs(d), d < 0 ? kPi : 0.0, 0, 0, 0);
       }},
      {"stroke_y", T_stroke, [=](const Transform& N, double t) {
         const double d = triangle(t, a, v);
         return s1WorkspacePose(N, 0, std::fabs(d), d < 0 ? -0.5 * kPi : 0.5 * kPi, 0, 0, 0);
       }},
      {"stroke_z", T_stroke, [=](const Transform& N, double t) {
         return s1WorkspacePose(N, triangle(t, a, v), 0, 0, 0, 0, 0);
       }},
      {"helix_s1", T_helix, [=](const Transform& N, double t) {
         const double u = t / T_helix;
         return s1WorkspacePose(N, -0.5 * ws.height + u * ws.height, r_h, 2 * kPi * turns * u, 0, 0, 0);
       }},
      {"sin_roll", T_sin, [=](const Transform& N, double t) { return s1WorkspacePose(N, 0, 0, 0, sinus(t), 0, 0); }},
      {"sin_pitch", T_sin, [=](const Transform& N, double t) { return s1WorkspacePose(N, 0, 0, 0, 0, sinus(t), 0); }},
      {"sin_yaw", T_sin, [=](const Transform& N, double t) { return s1WorkspacePose(N, 0, 0, 0, 0, 0, sinus(t)); }},
      {"sin_all", T_sin, [=](const Transform& N, double t) {
         return s1WorkspacePose(N, 0, 0, 0, sinus(t), sinus(t), sinus(t));
       }},
  };
}

}  // namespace

std::vector<PtmAccuracyRow> runPtmAccuracy(const PtmAccuracyOptions& o, const Progress& progress) {
  const PtmGeometry g = ptmPublishedGeometry();
  const Transform N = ptmNominalPose();
  const PtmSolver solver(g, PtmSolver::strokeAt(g, N, kPtmHalfStroke), PtmSolverConfig{});
  std::vector<PtmAccuracyRow> rows;
  const auto motions = anchorMotions();
  for (const AnchorMotion& m : motions) {
    // The pots within their tolerances, calibrated on the jig as the bench does.
    sim::StringPotAdc adc(firmware::simulatedPotAdc(o.sensors, o.seed));
    drivers::StringPotDriver pots(adc, firmware::calibratePotsOnJig(adc.config(), o.sensors, o.seed).calibration);
    PtmAccuracyRow row;
    row.motion = m.name;
    std::FILE* trace = nullptr;
    if (!o.trace_dir.empty()) {
      row.trace_path = o.trace_dir + "/ptm_" + m.name + ".csv";
      trace = openTrace(row.trace_path);
      std::fprintf(trace, "t_s,x_mm,y_mm,z_mm,e_x_mm,e_y_mm,e_z_mm,e_pos_mm,e_ori_deg,status\n");
    }
    PoseVector guess = poseFromTransform(N);
    const long n = std::lround(m.duration * o.rate_hz);
    for (long k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / o.rate_hz;
      const Transform T_true = m.pose(N, t);
      const StringLengths l_true = solver.inverseKinematics(T_true);
      std::array<double, 6> lengths{};
      for (std::size_t i = 0; i < 6; ++i) lengths[i] = l_true[static_cast<int>(i)];
      adc.convert(lengths, static_cast<hal::TimeNs>(std::llround(t * 1e9)));
      hal::StringLengthSample s;
      pots.read(s);
      ++row.samples;
      StringLengths l_meas;
      for (int i = 0; i < 6; ++i) l_meas[i] = s.length_m[static_cast<std::size_t>(i)];
      const PtmSolution sol = s.health.ok() ? solver.forwardKinematics(l_meas, guess) : PtmSolution{};
      if (!sol.ok()) {
        ++row.failures;
        continue;
      }
      guess = sol.pose;
      const Transform T_est = transformFromPose(sol.pose);
      const Vec3 e = T_est.t - T_true.t;
      const double e_ori = rotationVector(T_est.R * T_true.R.transpose()).norm();
      for (int i = 0; i < 3; ++i) row.mean_abs_error_mm[static_cast<std::size_t>(i)] += std::fabs(e[i]) * 1e3;
      row.mean_position_error_mm += e.norm() * 1e3;
      row.max_position_error_mm = std::fmax(row.max_position_error_mm, e.norm() * 1e3);
      row.mean_orientation_error_deg += radToDeg(e_ori);
      row.max_orientation_error_deg = std::fmax(row.max_orientation_error_deg, radToDeg(e_ori));
      const double e_q = radToDeg(quaternionDistance(T_est.R, T_true.R));
      row.mean_quaternion_distance_deg += e_q;
      row.max_quaternion_distance_deg = std::fmax(row.max_quaternion_distance_deg, e_q);
      if (trace != nullptr) {
        const Vec3 d = (T_true.t - N.t) * 1e3;
        std::fprintf(trace, "%.3f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%s\n", t, d.x(), d.y(), d.z(), e.x() * 1e3,
                     e.y() * 1e3, e.z() * 1e3, e.norm() * 1e3, radToDeg(e_ori), toString(sol.status));
      }
    }
    closeTrace(trace, row.trace_path);
    const double ok = static_cast<double>(row.samples - row.failures);
    if (ok > 0) {
      for (double& v : row.mean_abs_error_mm) v /= ok;
      row.mean_position_error_mm /= ok;
      row.mean_orientation_error_deg /= ok;
      row.mean_quaternion_distance_deg /= ok;
    }
    rows.push_back(row);
    if (progress) {
      progress("[" + std::to_string(rows.size()) + "/" + std::to_string(motions.size()) + "] " + row.motion +
               ": mean " + fixed(row.mean_position_error_mm, 3) + " mm, " + fixed(row.mean_orientation_error_deg, 3) +
               " deg, " + std::to_string(row.failures) + " failed solves");
    }
  }
  return rows;
}

const char* const kPtmAccuracyCsvHeader =
    "motion,samples,failures,mean_e_x_mm,mean_e_y_mm,mean_e_z_mm,mean_position_error_mm,max_position_error_mm,"
    "mean_orientation_error_deg,max_orientation_error_deg,mean_quaternion_distance_deg,max_quaternion_distance_deg";

void writePtmAccuracyCsv(std::ostream& out, const std::vector<PtmAccuracyRow>& rows) {
  out << kPtmAccuracyCsvHeader << "\n";
  for (const PtmAccuracyRow& r : rows) {
    out << r.motion << "," << r.samples << "," << r.failures;
    for (double v : r.mean_abs_error_mm) out << "," << fixed(v, 4);
    out << "," << fixed(r.mean_position_error_mm, 4) << "," << fixed(r.max_position_error_mm, 4) << ","
        << fixed(r.mean_orientation_error_deg, 4) << "," << fixed(r.max_orientation_error_deg, 4) << ","
        << fixed(r.mean_quaternion_distance_deg, 4) << "," << fixed(r.max_quaternion_distance_deg, 4) << "\n";
  }
}

void writePtmAccuracyMarkdown(std::ostream& out, const std::vector<PtmAccuracyRow>& rows) {
  out << "| motion | samples | failed | mean \\|e_x\\| [mm] | mean \\|e_y\\| [mm] | mean \\|e_z\\| [mm] | mean / max "
         "position [mm] | mean / max orientation, geodesic [deg] | mean / max quaternion distance [deg] |\n"
         "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const PtmAccuracyRow& r : rows) {
    out << "| " << r.motion << " | " << r.samples << " | " << r.failures;
    for (double v : r.mean_abs_error_mm) out << " | " << fixed(v, 3);
    out << " | " << fixed(r.mean_position_error_mm, 3) << " / " << fixed(r.max_position_error_mm, 3) << " | "
        << fixed(r.mean_orientation_error_deg, 3) << " / " << fixed(r.max_orientation_error_deg, 3) << " | "
        << fixed(r.mean_quaternion_distance_deg, 3) << " / " << fixed(r.max_quaternion_distance_deg, 3) << " |\n";
  }
}

std::vector<CalibrationRow> runCalibrationSurvey(const CalibrationSurveyOptions& o, const Progress& progress) {
  std::vector<CalibrationRow> rows;
  for (int k = 0; k < o.seeds; ++k) {
    CalibrationRow row;
    row.seed = o.first_seed + static_cast<std::uint32_t>(k);
    for (firmware::RigBuild rig : {firmware::RigBuild::kDesign, firmware::RigBuild::kToleranced}) {
      firmware::SimRunConfig cfg;
      cfg.seed = row.seed;
      cfg.rig = rig;
      cfg.duration = o.duration;
      const firmware::SimRunResult r = firmware::runSimulation(cfg);
      if (!r.calibration_ok) throw std::runtime_error(std::string("seed ") + std::to_string(row.seed) +
                                                      ": the rig's calibration failed (" + r.calibration_failure + ")");
      const bool design = rig == firmware::RigBuild::kDesign;
      (design ? row.rms_translation_design_mm : row.rms_translation_calibrated_mm) = r.rms_translation_error * 1e3;
      (design ? row.rms_rotation_design_deg : row.rms_rotation_calibrated_deg) = radToDeg(r.rms_rotation_error);
      if (!design) row.errors = r.calibration;
    }
    rows.push_back(row);
    if (progress) {
      progress("[" + std::to_string(k + 1) + "/" + std::to_string(o.seeds) + "] seed " + std::to_string(row.seed) +
               ": TCP tip " + fixed(row.errors.tcp_tip * 1e3, 3) + " mm, alignment RMS " +
               fixed(row.rms_translation_design_mm, 3) + " -> " + fixed(row.rms_translation_calibrated_mm, 3) + " mm");
    }
  }
  return rows;
}

const char* const kCalibrationCsvHeader =
    "seed,tcp_tip_mm,tcp_axis_deg,pivot_residual_max_mm,pot_length_max_mm,pot_scale_max_percent,pot_residual_max_mm,"
    "registration_entrance_mm,registration_axis_deg,registration_fre_mm,mount_angle_deg,rms_translation_design_mm,"
    "rms_translation_calibrated_mm,rms_rotation_design_deg,rms_rotation_calibrated_deg";

void writeCalibrationCsv(std::ostream& out, const std::vector<CalibrationRow>& rows) {
  out << kCalibrationCsvHeader << "\n";
  for (const CalibrationRow& r : rows) {
    const firmware::CalibrationErrors& e = r.errors;
    out << r.seed << "," << fixed(e.tcp_tip * 1e3, 4) << "," << fixed(radToDeg(e.tcp_axis), 4) << ","
        << fixed(e.tcp_residual_max * 1e3, 4) << "," << fixed(e.pot_length_max * 1e3, 4) << ","
        << fixed(e.pot_scale_max * 1e2, 4) << "," << fixed(e.pot_residual_max * 1e3, 4) << ","
        << fixed(e.registration_entrance * 1e3, 4) << "," << fixed(radToDeg(e.registration_axis), 4) << ","
        << fixed(e.registration_fre * 1e3, 4) << "," << fixed(radToDeg(e.mount_angle), 4) << ","
        << fixed(r.rms_translation_design_mm, 4) << "," << fixed(r.rms_translation_calibrated_mm, 4) << ","
        << fixed(r.rms_rotation_design_deg, 4) << "," << fixed(r.rms_rotation_calibrated_deg, 4) << "\n";
  }
}

void writeCalibrationMarkdown(std::ostream& out, const std::vector<CalibrationRow>& rows) {
  out << "| seed | TCP tip [mm] | TCP axis [deg] | pivot residual, max [mm] | pots: length at mid-stroke, max [mm] | "
         "pots: scale, max [%] | pots: fit residual, max [mm] | registration: entrance [mm] | registration: axis [deg] | "
         "FRE [mm] | mounting angle [deg] | alignment RMS, drawings / calibrated [mm] | rotation RMS, drawings / "
         "calibrated [deg] |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const CalibrationRow& r : rows) {
    const firmware::CalibrationErrors& e = r.errors;
    out << "| " << r.seed << " | " << fixed(e.tcp_tip * 1e3, 3) << " | " << fixed(radToDeg(e.tcp_axis), 2) << " | "
        << fixed(e.tcp_residual_max * 1e3, 3) << " | " << fixed(e.pot_length_max * 1e3, 3) << " | "
        << fixed(e.pot_scale_max * 1e2, 3) << " | " << fixed(e.pot_residual_max * 1e3, 3) << " | "
        << fixed(e.registration_entrance * 1e3, 3) << " | " << fixed(radToDeg(e.registration_axis), 2) << " | "
        << fixed(e.registration_fre * 1e3, 3) << " | " << fixed(radToDeg(e.mount_angle), 3) << " | "
        << fixed(r.rms_translation_design_mm, 3) << " / " << fixed(r.rms_translation_calibrated_mm, 3) << " | "
        << fixed(r.rms_rotation_design_deg, 2) << " / " << fixed(r.rms_rotation_calibrated_deg, 2) << " |\n";
  }
}

// ------------------------------------------------------------ estimator

namespace {

firmware::SimRunConfig estimatorRun(double speed, std::uint32_t seed, firmware::RigBuild rig,
                                    firmware::SensorRealism sensors, double duration,
                                    control::StringMeasurement measurement) {
  firmware::SimRunConfig c;
  c.pose_estimator.measurement = measurement;
  c.scenario = firmware::Scenario::kAlignmentCircle;
  c.scheme = ControlScheme::kHybrid;
  c.patient_speed = speed;
  c.duration = duration;
  c.sensors = sensors;
  c.rig = rig;
  c.seed = seed;
  c.canal = sim::findCanalModel("A1");
  c.insertion_depth = 0.006;
  c.k_f = 0.0;
  return c;
}

double ratio(double a, double b) { return b > 0 ? a / b : 0.0; }

}  // namespace

std::vector<EstimatorRow> runEstimator(const EstimatorOptions& o, const Progress& progress) {
  std::vector<EstimatorRow> rows;
  const PatientPoseEstimatorConfig defaults;
  const double q_scale[] = {0.1, 1.0, 10.0};
  const std::size_t total = 2 * o.speeds.size() * static_cast<std::size_t>(o.seeds) + 9;
  auto report = [&](const EstimatorRow& row) {
    if (!progress) return;
    const firmware::SimRunResult& r = row.run.result;
    progress("[" + std::to_string(rows.size()) + "/" + std::to_string(total) + "] " + row.run.label + ": Kalman " +
             fixed(r.estimator_error.rms_translation * 1e3, 3) + " mm, " +
             fixed(radToDeg(r.estimator_error.rms_rotation), 3) + " deg RMS; peak speed " +
             fixed(r.peak_estimator_speed * 1e3, 2) + " of " + fixed(r.peak_true_speed * 1e3, 2) + " mm/s");
  };
  for (const firmware::RigBuild rig : {firmware::RigBuild::kDesign, firmware::RigBuild::kToleranced}) {
    for (const double v : o.speeds) {
      for (int k = 0; k < o.seeds; ++k) {
        const std::uint32_t seed = o.first_seed + static_cast<std::uint32_t>(k);
        EstimatorRow row;
        const std::string label = std::string("estimator_") + firmware::toString(rig) + "_" + fixed(v * 1e3, 1) +
                                  "_seed" + std::to_string(seed);
        row.run = runClosedLoop(label, estimatorRun(v, seed, rig, o.sensors, o.duration, o.measurement), std::string());
        rows.push_back(row);
        report(rows.back());
      }
    }
  }
  for (const double sa : q_scale) {
    for (const double sw : q_scale) {
      firmware::SimRunConfig c =
          estimatorRun(o.speeds.back(), o.first_seed, firmware::RigBuild::kDesign, o.sensors, o.duration,
                       o.measurement);
      c.pose_estimator.accel_density = defaults.accel_density * sa;
      c.pose_estimator.angular_accel_density = defaults.angular_accel_density * sw;
      EstimatorRow row;
      row.sweep = true;
      row.run = runClosedLoop("estimator_sweep_qa" + fixed(sa, 1) + "_qw" + fixed(sw, 1), c, std::string());
      rows.push_back(row);
      report(rows.back());
    }
  }
  return rows;
}

const char* const kEstimatorCsvHeader =
    "part,rig,speed_mm_s,seed,accel_density_m2_s3,angular_accel_density_rad2_s3,"
    "kalman_rms_mm,kalman_max_mm,kalman_rms_deg,kalman_max_deg,tracker_rms_mm,tracker_max_mm,tracker_rms_deg,"
    "tracker_max_deg,ptm_rms_mm,ptm_max_mm,ptm_rms_deg,ptm_max_deg,peak_true_speed_mm_s,peak_kalman_speed_mm_s,"
    "peak_true_angular_deg_s,peak_kalman_angular_deg_s,peak_s3_speed_mm_s,peak_s3_angular_deg_s,mean_nis,"
    "ticks,verdict";

void writeEstimatorCsv(std::ostream& out, const std::vector<EstimatorRow>& rows) {
  out << kEstimatorCsvHeader << "\n";
  for (const EstimatorRow& row : rows) {
    const firmware::SimRunConfig& c = row.run.config;
    const firmware::SimRunResult& r = row.run.result;
    out << (row.sweep ? "sweep" : "runs") << "," << firmware::toString(c.rig) << "," << fixed(c.patient_speed * 1e3, 1)
        << "," << c.seed << "," << c.pose_estimator.accel_density << "," << c.pose_estimator.angular_accel_density;
    for (const firmware::PoseEstimateErrors* e : {&r.estimator_error, &r.tracker_error, &r.ptm_error}) {
      out << "," << fixed(e->rms_translation * 1e3, 4) << "," << fixed(e->max_translation * 1e3, 4) << ","
          << fixed(radToDeg(e->rms_rotation), 4) << "," << fixed(radToDeg(e->max_rotation), 4);
    }
    out << "," << fixed(r.peak_true_speed * 1e3, 4) << "," << fixed(r.peak_estimator_speed * 1e3, 4) << ","
        << fixed(radToDeg(r.peak_true_angular_speed), 4) << "," << fixed(radToDeg(r.peak_estimator_angular_speed), 4)
        << "," << fixed(r.max_patient_speed_estimate * 1e3, 4) << ","
        << fixed(radToDeg(r.max_patient_angular_speed_estimate), 4) << "," << fixed(r.mean_estimator_nis, 3) << ","
        << r.estimate_ticks << "," << verdictName(r.verdict) << "\n";
  }
}

void writeEstimatorMarkdown(std::ostream& out, const std::vector<EstimatorRow>& rows) {
  // Per rig and speed, the worst seed of each column.
  out << "| rig | speed [mm/s] | seeds | Kalman RMS [mm / deg] | tracker RMS [mm / deg] | raw PTM RMS [mm / deg] "
         "| Kalman max [mm / deg] | peak speed, Kalman / true | peak angular speed, Kalman / true "
         "| S3 speed judged / true (speed, angular) | mean NIS |\n";
  out << "|---|---:|---:|---|---|---|---|---|---|---|---|\n";
  struct Worst {
    double k_t = 0, k_r = 0, t_t = 0, t_r = 0, p_t = 0, p_r = 0, km_t = 0, km_r = 0;
    double sp_lo = 1e9, sp_hi = 0, an_lo = 1e9, an_hi = 0, w_sp = 0, w_an = 0, nis_lo = 1e9, nis_hi = 0;
    int n = 0;
  };
  for (const firmware::RigBuild rig : {firmware::RigBuild::kDesign, firmware::RigBuild::kToleranced}) {
    std::vector<double> speeds;
    for (const EstimatorRow& row : rows) {
      if (row.sweep || row.run.config.rig != rig) continue;
      if (std::find(speeds.begin(), speeds.end(), row.run.config.patient_speed) == speeds.end()) {
        speeds.push_back(row.run.config.patient_speed);
      }
    }
    for (const double v : speeds) {
      Worst w;
      for (const EstimatorRow& row : rows) {
        if (row.sweep || row.run.config.rig != rig || row.run.config.patient_speed != v) continue;
        const firmware::SimRunResult& r = row.run.result;
        w.k_t = std::fmax(w.k_t, r.estimator_error.rms_translation);
        w.k_r = std::fmax(w.k_r, r.estimator_error.rms_rotation);
        w.t_t = std::fmax(w.t_t, r.tracker_error.rms_translation);
        w.t_r = std::fmax(w.t_r, r.tracker_error.rms_rotation);
        w.p_t = std::fmax(w.p_t, r.ptm_error.rms_translation);
        w.p_r = std::fmax(w.p_r, r.ptm_error.rms_rotation);
        w.km_t = std::fmax(w.km_t, r.estimator_error.max_translation);
        w.km_r = std::fmax(w.km_r, r.estimator_error.max_rotation);
        const double sp = ratio(r.peak_estimator_speed, r.peak_true_speed);
        const double an = ratio(r.peak_estimator_angular_speed, r.peak_true_angular_speed);
        w.sp_lo = std::fmin(w.sp_lo, sp);
        w.sp_hi = std::fmax(w.sp_hi, sp);
        w.an_lo = std::fmin(w.an_lo, an);
        w.an_hi = std::fmax(w.an_hi, an);
        w.w_sp = std::fmax(w.w_sp, ratio(r.max_patient_speed_estimate, r.peak_true_speed));
        w.w_an = std::fmax(w.w_an, ratio(r.max_patient_angular_speed_estimate, r.peak_true_angular_speed));
        w.nis_lo = std::fmin(w.nis_lo, r.mean_estimator_nis);
        w.nis_hi = std::fmax(w.nis_hi, r.mean_estimator_nis);
        ++w.n;
      }
      out << "| " << firmware::toString(rig) << " | " << fixed(v * 1e3, 1) << " | " << w.n << " | "
          << fixed(w.k_t * 1e3, 3) << " / " << fixed(radToDeg(w.k_r), 3) << " | " << fixed(w.t_t * 1e3, 3) << " / "
          << fixed(radToDeg(w.t_r), 3) << " | " << fixed(w.p_t * 1e3, 3) << " / " << fixed(radToDeg(w.p_r), 3) << " | "
          << fixed(w.km_t * 1e3, 3) << " / " << fixed(radToDeg(w.km_r), 3) << " | " << fixed(w.sp_lo, 2) << "–"
          << fixed(w.sp_hi, 2) << " | " << fixed(w.an_lo, 2) << "–" << fixed(w.an_hi, 2) << " | "
          << fixed(w.w_sp, 2) << ", " << fixed(w.w_an, 2) << " | " << fixed(w.nis_lo, 2) << "–" << fixed(w.nis_hi, 2)
          << " |\n";
    }
  }
  out << "\nThe motion model's densities about their defaults (q_a " << PatientPoseEstimatorConfig{}.accel_density
      << " m²/s³, q_alpha " << PatientPoseEstimatorConfig{}.angular_accel_density
      << " rad²/s³), the design rig, the fastest speed, the first seed:\n\n";
  out << "| q_a [m²/s³] | q_alpha [rad²/s³] | Kalman RMS [mm / deg] | Kalman max [mm / deg] "
         "| peak speed, Kalman / true | peak angular speed, Kalman / true | mean NIS |\n";
  out << "|---:|---:|---|---|---:|---:|---:|\n";
  for (const EstimatorRow& row : rows) {
    if (!row.sweep) continue;
    const firmware::SimRunResult& r = row.run.result;
    const PatientPoseEstimatorConfig& pc = row.run.config.pose_estimator;
    out << "| " << pc.accel_density << " | " << pc.angular_accel_density << " | "
        << fixed(r.estimator_error.rms_translation * 1e3, 3) << " / " << fixed(radToDeg(r.estimator_error.rms_rotation), 3)
        << " | " << fixed(r.estimator_error.max_translation * 1e3, 3) << " / "
        << fixed(radToDeg(r.estimator_error.max_rotation), 3) << " | "
        << fixed(ratio(r.peak_estimator_speed, r.peak_true_speed), 2) << " | "
        << fixed(ratio(r.peak_estimator_angular_speed, r.peak_true_angular_speed), 2) << " | "
        << fixed(r.mean_estimator_nis, 2) << " |\n";
  }
  // The measurement's translation noise at the tooth, by direction: what
  // bounds how fast a jump of the jaw can be told from it
  // (docs/pose-estimator.md).
  const double sigma_l = PatientPoseEstimatorConfig{}.string_sigma;
  Mat6 C_B;
  if (ptmPoseCovariance(ptmPublishedGeometry(), ptmNominalPose(), sigma_l, &C_B)) {
    const Mat6 R_z = toothPoseCovariance(C_B, Transform{}, ptmNominalPose(), nominalSystemGeometry(0.006).T_A_P);
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(R_z.topLeftCorner<3, 3>());
    out << "\nOne PTM solution's translation error at the tooth (the estimator's measurement covariance at the "
           "PTM's nominal pose, the tooth of the file 6 mm deep, strings of "
        << fixed(sigma_l * 1e3, 3) << " mm): standard deviations " << fixed(std::sqrt(eig.eigenvalues()[0]) * 1e3, 3)
        << ", " << fixed(std::sqrt(eig.eigenvalues()[1]) * 1e3, 3) << " and "
        << fixed(std::sqrt(eig.eigenvalues()[2]) * 1e3, 3) << " mm along its principal directions.\n";
  }
}


// ------------------------------------------------------------ soak

namespace {

// Gathers a run's spans from inside its loop: no allocation, no lock (one
// observer per run, on the run's thread).
class SoakObserver final : public firmware::SimRunObserver {
 public:
  // span_seconds: the length of a span; spans: as many as the run can fill.
  SoakObserver(double span_seconds, std::size_t spans, long (*heap)()) : span_s_(span_seconds), heap_(heap), spans_(spans) {
    for (std::size_t i = 0; i < spans_.size(); ++i) {
      spans_[i].from = static_cast<double>(i) * span_s_;
      spans_[i].to = spans_[i].from;
    }
  }
  void started() override {
    if (heap_ != nullptr) mark_ = heap_();
  }
  void task(firmware::TaskId id, std::int64_t cpu_ns) override {
    SoakSpan& s = spans_[current_];
    const auto i = static_cast<std::size_t>(id);
    if (cpu_ns > s.max_task_cpu_ns[i]) s.max_task_cpu_ns[i] = cpu_ns;
    if (cpu_ns > largest_[current_]) {
      largest_[current_] = cpu_ns;
      s.max_task_cpu_at = last_t_;
    }
    if (cpu_ns > firmware::kTaskTable[i].budget_ns) ++s.over_budget[i];
    std::size_t bin = 0;
    while (bin < SoakSpan::kCpuBinEdges_us.size() && static_cast<double>(cpu_ns) * 1e-3 >= SoakSpan::kCpuBinEdges_us[bin]) ++bin;
    ++s.cpu_histogram[bin];
  }
  void tick(const firmware::ControllerRecord& r, const control::Vec6& e) override {
    const double t = static_cast<double>(r.t_ns) * 1e-9;
    std::size_t k = span_s_ > 0 ? static_cast<std::size_t>(t / span_s_) : 0;
    if (k >= spans_.size()) k = spans_.size() - 1;
    if (k != current_) {
      closeHeap();
      current_ = k;
    }
    SoakSpan& s = spans_[current_];
    ++s.ticks;
    s.to = t;
    last_t_ = t;  // the next tick's tasks are timed after this record
    const double et = e.head<3>().norm(), er = e.tail<3>().norm();
    sums_[current_].t2 += et * et;
    sums_[current_].r2 += er * er;
    s.max_translation = std::max(s.max_translation, et);
    s.max_rotation = std::max(s.max_rotation, er);
    if (r.ptm_status != 0) ++s.ptm_failed_ticks;
    s.max_ptm_iterations = std::max(s.max_ptm_iterations, static_cast<int>(r.ptm_iterations));
    if (r.verdict != firmware::Verdict::kOk) ++s.non_ok_ticks;
    s.max_force = std::max(s.max_force, r.wrench_F.head<3>().norm());
    s.max_p_adm = std::max(s.max_p_adm, r.p_adm.head<3>().norm());
  }
  void finished() override { closeHeap(); }

  // The spans that saw ticks, their RMS figures made.
  std::vector<SoakSpan> spans() const {
    std::vector<SoakSpan> out;
    for (std::size_t i = 0; i < spans_.size(); ++i) {
      if (spans_[i].ticks == 0) continue;
      SoakSpan s = spans_[i];
      const double n = static_cast<double>(s.ticks);
      s.rms_translation = std::sqrt(sums_[i].t2 / n);
      s.rms_rotation = std::sqrt(sums_[i].r2 / n);
      out.push_back(s);
    }
    return out;
  }

 private:
  void closeHeap() {
    if (heap_ == nullptr) return;
    const long now = heap_();
    spans_[current_].heap_allocations = (spans_[current_].heap_allocations < 0 ? 0 : spans_[current_].heap_allocations) + now - mark_;
    mark_ = now;
  }
  struct Sums {
    double t2 = 0, r2 = 0;
  };
  double span_s_;
  long (*heap_)();
  std::vector<SoakSpan> spans_;
  std::vector<Sums> sums_ = std::vector<Sums>(spans_.size());
  std::vector<std::int64_t> largest_ = std::vector<std::int64_t>(spans_.size(), 0);
  double last_t_ = 0;  // s, the last record's (0 before the first)
  std::size_t current_ = 0;
  long mark_ = 0;
};

constexpr double kSoakMaxTreatment = 900.0;  // s, as the pre-clinical evaluation

// The index-th randomized treatment of the soak (deterministic in seed and index).
SoakProcedure soakProcedure(const SoakOptions& soak, int index, firmware::SimRunConfig& config) {
  sim::Xorshift64Star rng(0x5eed0000ULL + static_cast<std::uint64_t>(soak.seed) * 1000003ULL +
                          static_cast<std::uint64_t>(index));
  for (int i = 0; i < 4; ++i) rng.next();  // nearby states: let them part first
  SoakProcedure p;
  p.index = index;
  const int m = std::min(9, static_cast<int>(rng.uniformOpen() * 10.0));
  p.model = kPreclinicalModels[m];
  const bool circle = rng.uniformOpen() < 0.5;
  p.motion = circle ? "circle" : "random";
  // Whole hundredths of mm/s, so that the command line carries it exactly.
  p.speed = std::round(150.0 + rng.uniformOpen() * 100.0) * 1e-5;
  p.seed = static_cast<std::uint32_t>(rng.next() & 0x7fffffffU);
  p.fracture_check = soak.file_fracture_check;
  p.fracture_loaded_torque = soak.fracture_loaded_torque;
  p.variant = soak.variant;
  p.torque_prediction_horizon = soak.torque_prediction_horizon;
  PreclinicalOptions o;
  o.speed = p.speed;
  o.seed = p.seed;
  o.sensors = soak.sensors;
  o.max_duration = kSoakMaxTreatment;
  o.file_fracture_check = soak.file_fracture_check;
  o.fracture_loaded_torque = soak.fracture_loaded_torque;
  o.variant = soak.variant;
  o.torque_prediction_horizon = soak.torque_prediction_horizon;
  config = treatmentConfig(p.model.c_str(), o, p.files, p.file_count);
  config.scenario = circle ? firmware::Scenario::kAlignmentCircle : firmware::Scenario::kRandom;
  return p;
}

// Where two runs of the same configuration differ (empty: nowhere).
std::string resultDifference(const firmware::SimRunResult& a, const firmware::SimRunResult& b) {
  if (a.ticks != b.ticks) return "ticks " + std::to_string(a.ticks) + " / " + std::to_string(b.ticks);
  if (a.final_state != b.final_state) return "final state";
  if (a.verdict != b.verdict || a.reason != b.reason) return "verdict";
  if (a.timeline_count != b.timeline_count) return "state changes";
  if (a.reverse_events != b.reverse_events) return "Reverse events";
  if (a.max_apical_force != b.max_apical_force) return "max apical force";
  if (a.max_true_axial_torque != b.max_true_axial_torque) return "max axial torque";
  if (a.canal_volume_after != b.canal_volume_after) return "volume after";
  if (a.shaped_radius != b.shaped_radius) return "shaped radius";
  if (a.rms_translation_error != b.rms_translation_error) return "tracking error";
  if (a.mean_estimator_nis != b.mean_estimator_nis) return "estimator NIS";
  if (a.max_innovation_sum != b.max_innovation_sum) return "estimator innovation sum";
  return std::string();
}

}  // namespace

std::string soakProcedureCommand(const SoakProcedure& p) {
  std::string files = p.files;
  std::replace(files.begin(), files.end(), ' ', ',');
  return "dentibot sim --procedure --canal " + p.model + " --file " + files + " --scenario " +
         (p.motion == "circle" ? "alignment" : "random") + " --speed " + fixed(p.speed * 1e3, 2) +
         " --kf 0 --depth -1 --duration " + fixed(kSoakMaxTreatment, 0) + " --seed " + std::to_string(p.seed) +
         (p.fracture_check ? "" : " --fracture-check off") +
         (p.fracture_loaded_torque >= 0 ? " --fracture-loaded-torque " + fixed(p.fracture_loaded_torque * 1e3, 2) : "") +
         variantOptions(p.variant) +
         (p.torque_prediction_horizon >= 0 ? " --reverse-prediction " + fixed(p.torque_prediction_horizon * 1e3, 0) : "");
}

SoakResult runSoak(const SoakOptions& o, const Progress& progress) {
  const auto wall0 = std::chrono::steady_clock::now();
  SoakResult soak;
  soak.heap_counted = o.thread_heap_allocations != nullptr;
  const double target = o.hours * 3600.0;
  std::mutex mutex;  // guards what follows
  std::vector<SoakProcedure> done;
  int next_index = 0;
  double prefix_time = 0;  // simulated time of the procedures 0 .. prefix_count - 1, all finished
  int prefix_count = 0;
  bool continuous_taken = false;
  auto report = [&](const std::string& line) {
    if (progress) progress(line);
  };
  auto worker = [&]() {
    for (;;) {
      int index = -1;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (!continuous_taken) {
          continuous_taken = true;
        } else {
          // Finished procedures in index order cover the target: no more.
          std::sort(done.begin(), done.end(), [](const SoakProcedure& a, const SoakProcedure& b) { return a.index < b.index; });
          while (prefix_count < static_cast<int>(done.size()) && done[static_cast<std::size_t>(prefix_count)].index == prefix_count) {
            prefix_time += done[static_cast<std::size_t>(prefix_count)].simulated;
            ++prefix_count;
          }
          if (prefix_time >= target) return;
          index = next_index++;
        }
      }
      if (index < 0) {
        firmware::SimRunConfig c;
        c.scenario = firmware::Scenario::kRandom;
        c.scheme = control::ControlScheme::kHybrid;
        c.patient_speed = 2.5e-3;
        c.duration = target;
        c.seed = o.seed;
        c.sensors = o.sensors;
        // The same controller as the treatments': the loop's pose and the
        // estimator's reading (the contact options do nothing in free air).
        o.variant.applyTo(c);
        SoakObserver observer(3600.0, static_cast<std::size_t>(std::ceil(o.hours)) + 1, o.thread_heap_allocations);
        c.observer = &observer;
        firmware::SimRunResult r = firmware::runSimulation(c);
        std::vector<SoakSpan> hours = observer.spans();
        std::lock_guard<std::mutex> lock(mutex);
        soak.continuous = r;
        soak.hours = std::move(hours);
        report("continuous: " + fixed(o.hours, 2) + " h of tracking in " + fixed(r.wall_seconds, 0) + " s");
        continue;
      }
      firmware::SimRunConfig c;
      SoakProcedure p = soakProcedure(o, index, c);
      SoakObserver observer(0.0, 1, o.thread_heap_allocations);
      c.observer = &observer;
      p.result = firmware::runSimulation(c);
      const std::vector<SoakSpan> spans = observer.spans();
      if (!spans.empty()) p.span = spans.front();
      p.simulated = static_cast<double>(p.result.ticks) / c.inner_rate_hz;
      p.success = treatmentSucceeded(p.result, p.file_count);
      p.outcome = treatmentOutcome(p.result);
      std::lock_guard<std::mutex> lock(mutex);
      report("[" + std::to_string(index + 1) + "] " + p.model + " " + p.motion + " " + fixed(p.speed * 1e3, 2) +
             " mm/s seed " + std::to_string(p.seed) + ": " + p.outcome);
      done.push_back(std::move(p));
    }
  };
  std::vector<std::thread> threads;
  for (int i = 0; i < std::max(1, o.threads); ++i) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  // The shortest prefix in index order that covers the target: the same
  // set of procedures whatever the threads' timing.
  std::sort(done.begin(), done.end(), [](const SoakProcedure& a, const SoakProcedure& b) { return a.index < b.index; });
  double sum = 0;
  for (SoakProcedure& p : done) {
    if (sum >= target) break;
    sum += p.simulated;
    soak.procedures.push_back(std::move(p));
  }
  if (!soak.procedures.empty()) {
    firmware::SimRunConfig c;
    soakProcedure(o, 0, c);
    const firmware::SimRunResult again = firmware::runSimulation(c);
    soak.repeat_difference = resultDifference(soak.procedures.front().result, again);
    soak.repeat_identical = soak.repeat_difference.empty();
    report(std::string("the first procedure again: ") + (soak.repeat_identical ? "the same bit for bit" : "differs in " + soak.repeat_difference));
  }
  soak.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return soak;
}

namespace {

// The largest CPU time of any task in the span and which task it was.
std::string largestTask(const SoakSpan& s) {
  std::size_t k = 0;
  for (std::size_t i = 1; i < s.max_task_cpu_ns.size(); ++i) {
    if (s.max_task_cpu_ns[i] > s.max_task_cpu_ns[k]) k = i;
  }
  return fixed(static_cast<double>(s.max_task_cpu_ns[k]) * 1e-3, 1) + " µs (" + firmware::kTaskTable[k].name + ")";
}

std::uint64_t overBudget(const SoakSpan& s) {
  std::uint64_t n = 0;
  for (const std::uint64_t v : s.over_budget) n += v;
  return n;
}

std::uint32_t executiveOverruns(const firmware::ExecutiveStats& e) {
  std::uint32_t n = e.tick_overruns + e.slips + e.skipped;
  for (const firmware::TaskStats& t : e.tasks) n += t.overruns;
  return n;
}

std::string heapCell(long n) { return n < 0 ? "not counted" : std::to_string(n); }

// Over several spans: the sum of the heap counts (-1 when not counted).
long heapSum(const std::vector<const SoakSpan*>& spans) {
  long n = 0;
  for (const SoakSpan* s : spans) {
    if (s->heap_allocations < 0) return -1;
    n += s->heap_allocations;
  }
  return n;
}

// Least-squares slope of y over x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  if (x.size() < 2) return 0.0;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  const double d = n * sxx - sx * sx;
  return d != 0 ? (n * sxy - sx * sy) / d : 0.0;
}

}  // namespace

const char* const kSoakHoursCsvHeader =
    "hour,ticks,rms_translation_mm,max_translation_mm,rms_rotation_deg,max_rotation_deg,ptm_failed_ticks,"
    "max_ptm_iterations,non_ok_ticks,max_force_N,max_p_adm_mm,max_cpu_sample_us,max_cpu_estimate_us,"
    "max_cpu_supervise_us,max_cpu_procedure_us,max_cpu_decide_us,max_cpu_control_us,max_cpu_actuate_us,"
    "max_cpu_publish_us,task_runs_over_budget,heap_allocations";

void writeSoakHoursCsv(std::ostream& out, const SoakResult& soak) {
  out << kSoakHoursCsvHeader << "\n";
  for (std::size_t h = 0; h < soak.hours.size(); ++h) {
    const SoakSpan& s = soak.hours[h];
    out << h + 1 << "," << s.ticks << "," << fixed(s.rms_translation * 1e3, 4) << "," << fixed(s.max_translation * 1e3, 4)
        << "," << fixed(radToDeg(s.rms_rotation), 4) << "," << fixed(radToDeg(s.max_rotation), 4) << ","
        << s.ptm_failed_ticks << "," << s.max_ptm_iterations << "," << s.non_ok_ticks << "," << fixed(s.max_force, 4)
        << "," << fixed(s.max_p_adm * 1e3, 4);
    for (const std::int64_t ns : s.max_task_cpu_ns) out << "," << fixed(static_cast<double>(ns) * 1e-3, 1);
    out << "," << overBudget(s) << "," << s.heap_allocations << "\n";
  }
}

const char* const kSoakProceduresCsvHeader =
    "index,model,files,motion,speed_mm_s,seed,simulated_s,success,file_fractured,ledge,verdict,reason,"
    "max_axial_torque_mNm,max_apical_force_N,reverse_events,files_to_apex,enlargement_ratio,ticks,"
    "max_task_cpu_us,max_task_cpu_after_s,task_runs_over_budget,executive_overruns,heap_allocations,ptm_failed_ticks,outcome";

void writeSoakProceduresCsv(std::ostream& out, const SoakResult& soak) {
  out << kSoakProceduresCsvHeader << "\n";
  for (const SoakProcedure& p : soak.procedures) {
    const firmware::SimRunResult& r = p.result;
    std::int64_t cpu = 0;
    for (const std::int64_t ns : p.span.max_task_cpu_ns) cpu = std::max(cpu, ns);
    out << p.index << "," << p.model << "," << p.files << "," << p.motion << "," << fixed(p.speed * 1e3, 2) << ","
        << p.seed << "," << fixed(p.simulated, 2) << "," << (p.success ? 1 : 0) << "," << (r.file_fractured ? 1 : 0)
        << "," << (r.ledge ? 1 : 0) << "," << firmware::toString(r.verdict) << "," << firmware::toString(r.reason) << ","
        << fixed(r.max_true_axial_torque * 1e3, 3) << "," << fixed(r.max_apical_force, 3) << "," << r.reverse_events
        << "," << r.apex_signals << "," << fixed(r.canal_volume_after / r.canal_volume_before, 4) << "," << r.ticks
        << "," << fixed(static_cast<double>(cpu) * 1e-3, 1) << "," << fixed(p.span.max_task_cpu_at, 2) << ","
        << overBudget(p.span) << ","
        << executiveOverruns(r.executive) << "," << p.span.heap_allocations << "," << p.span.ptm_failed_ticks << ",\""
        << p.outcome << "\"\n";
  }
}

void writeSoakMarkdown(std::ostream& out, const SoakResult& soak) {
  // The two parts side by side.
  std::vector<const SoakSpan*> hours, procs;
  for (const SoakSpan& s : soak.hours) hours.push_back(&s);
  for (const SoakProcedure& p : soak.procedures) procs.push_back(&p.span);
  auto sumOf = [](const std::vector<const SoakSpan*>& v, auto f) {
    std::uint64_t n = 0;
    for (const SoakSpan* s : v) n += f(*s);
    return n;
  };
  auto maxCpu = [](const std::vector<const SoakSpan*>& v) {
    SoakSpan m;
    for (const SoakSpan* s : v) {
      for (std::size_t i = 0; i < m.max_task_cpu_ns.size(); ++i) m.max_task_cpu_ns[i] = std::max(m.max_task_cpu_ns[i], s->max_task_cpu_ns[i]);
    }
    return m;
  };
  double proc_time = 0;
  std::uint64_t proc_ticks = 0, proc_exec = 0;
  int fractures = 0, ledges = 0, freezes = 0, successes = 0, s2 = 0;
  double proc_innovation = 0;
  for (const SoakProcedure& p : soak.procedures) {
    proc_innovation = std::fmax(proc_innovation, p.result.max_innovation_sum);
    s2 += firmware::s2ExceededInTruth(p.result) ? 1 : 0;
    proc_time += p.simulated;
    proc_ticks += p.result.ticks;
    proc_exec += executiveOverruns(p.result.executive);
    fractures += p.result.file_fractured ? 1 : 0;
    ledges += p.result.ledge ? 1 : 0;
    freezes += p.result.verdict == firmware::Verdict::kFreeze ? 1 : 0;
    successes += p.success ? 1 : 0;
  }
  double cont_time = 0;
  for (const SoakSpan& s : soak.hours) cont_time = std::max(cont_time, s.to);
  const SoakSpan cont_cpu = maxCpu(hours), proc_cpu = maxCpu(procs);
  out << "| | continuous (one controller) | procedures (one controller each) |\n|---|---:|---:|\n"
      << "| simulated time [h] | " << fixed(cont_time / 3600.0, 2) << " | " << fixed(proc_time / 3600.0, 2) << " |\n"
      << "| runs / ticks | 1 / " << soak.continuous.ticks << " | " << soak.procedures.size() << " / " << proc_ticks << " |\n"
      << "| executive overruns, slips, skipped deadlines (its simulated clock) | "
      << executiveOverruns(soak.continuous.executive) << " | " << proc_exec << " |\n"
      << "| task runs over their budget (CPU time on this host) | "
      << sumOf(hours, [](const SoakSpan& s) { return overBudget(s); }) << " | "
      << sumOf(procs, [](const SoakSpan& s) { return overBudget(s); }) << " |\n"
      << "| largest CPU time of a task | " << largestTask(cont_cpu) << " | " << largestTask(proc_cpu) << " |\n"
      << "| heap allocations from the first tick to the last | " << heapCell(heapSum(hours)) << " | "
      << heapCell(heapSum(procs)) << " |\n"
      << "| ticks with a PTM solve not converged | " << sumOf(hours, [](const SoakSpan& s) { return s.ptm_failed_ticks; })
      << " | " << sumOf(procs, [](const SoakSpan& s) { return s.ptm_failed_ticks; }) << " |\n"
      << "| ticks with a verdict other than OK | " << sumOf(hours, [](const SoakSpan& s) { return s.non_ok_ticks; })
      << " | " << sumOf(procs, [](const SoakSpan& s) { return s.non_ok_ticks; }) << " |\n"
      << "| largest sum of the pose estimator's innovations over "
      << firmware::ControllerApp::kInnovationWindow << " updates (the supervisor's PTM-consistency FREEZE beyond "
      << fixed(fsm::SupervisorConfig{}.ptm_innovation_limit, 0) << ") | " << fixed(soak.continuous.max_innovation_sum, 1)
      << " | " << fixed(proc_innovation, 1) << " |\n"
      << "| telemetry ring records dropped | " << soak.continuous.telemetry_dropped << " | "
      << [&] {
           std::uint64_t n = 0;
           for (const SoakProcedure& p : soak.procedures) n += p.result.telemetry_dropped;
           return n;
         }()
      << " |\n"
      << "| treatments: succeeded / fractures / ledges / FREEZEs | | " << successes << " / " << fractures << " / " << ledges
      << " / " << freezes << " |\n"
      << "| treatments with S2 exceeded in the plant's truth (apical force above 3.9 N or axial torque above 12 mN·m) | | "
      << s2 << " |\n"
      << "| the first procedure run again | | "
      << (soak.repeat_identical ? std::string("the same bit for bit") : "differs: " + soak.repeat_difference) << " |\n\n";
  // Task runs by CPU time.
  out << "Task runs by their CPU time on this host (every task of every tick):\n\n| CPU time | continuous | procedures |\n|---|---:|---:|\n";
  for (std::size_t b = 0; b < SoakSpan{}.cpu_histogram.size(); ++b) {
    const auto& edges = SoakSpan::kCpuBinEdges_us;
    std::string label = b == 0 ? "below " + fixed(edges[0], 0) + " µs"
                        : b == edges.size() ? fixed(edges[b - 1], 0) + " µs and more"
                                            : fixed(edges[b - 1], 0) + "–" + fixed(edges[b], 0) + " µs";
    out << "| " << label << " | " << sumOf(hours, [b](const SoakSpan& s) { return s.cpu_histogram[b]; }) << " | "
        << sumOf(procs, [b](const SoakSpan& s) { return s.cpu_histogram[b]; }) << " |\n";
  }
  out << "\n";

  // Growth: hour by hour, and the trend of each error over the hours.
  if (!soak.hours.empty()) {
    std::vector<double> x, t_rms, r_rms, p_adm;
    for (std::size_t h = 0; h < soak.hours.size(); ++h) {
      x.push_back(static_cast<double>(h + 1));
      t_rms.push_back(soak.hours[h].rms_translation * 1e3);
      r_rms.push_back(radToDeg(soak.hours[h].rms_rotation));
      p_adm.push_back(soak.hours[h].max_p_adm * 1e3);
    }
    out << "The continuous run hour by hour (the true tooth pose in {F} against its start pose; |p_adm|: the "
           "admittance's translation offset; CPU: the largest of any task):\n\n"
        << "| hour | RMS / max error [mm] | RMS / max error [deg] | PTM not converged / max iterations | non-OK ticks | "
           "max |f| [N] | max |p_adm| [mm] | largest task CPU | over budget | heap allocations |\n"
           "|---:|---|---|---|---:|---:|---:|---|---:|---:|\n";
    for (std::size_t h = 0; h < soak.hours.size(); ++h) {
      const SoakSpan& s = soak.hours[h];
      out << "| " << h + 1 << " | " << fixed(s.rms_translation * 1e3, 3) << " / " << fixed(s.max_translation * 1e3, 3)
          << " | " << fixed(radToDeg(s.rms_rotation), 3) << " / " << fixed(radToDeg(s.max_rotation), 3) << " | "
          << s.ptm_failed_ticks << " / " << s.max_ptm_iterations << " | " << s.non_ok_ticks << " | "
          << fixed(s.max_force, 3) << " | " << fixed(s.max_p_adm * 1e3, 3) << " | " << largestTask(s) << " after "
          << fixed(s.max_task_cpu_at, 2) << " s | "
          << overBudget(s) << " | " << heapCell(s.heap_allocations) << " |\n";
    }
    const double mean_t = std::accumulate(t_rms.begin(), t_rms.end(), 0.0) / static_cast<double>(t_rms.size());
    const double mean_r = std::accumulate(r_rms.begin(), r_rms.end(), 0.0) / static_cast<double>(r_rms.size());
    out << "\nTrend over the hours (least-squares slope): RMS error " << fixed(slope(x, t_rms) * 1e3, 2)
        << " µm per hour (mean " << fixed(mean_t, 3) << " mm), " << fixed(slope(x, r_rms) * 1e3, 2)
        << " millidegrees per hour (mean " << fixed(mean_r, 3) << " deg); max |p_adm| " << fixed(slope(x, p_adm) * 1e3, 2)
        << " µm per hour.\n\n";
  }

  // The procedures by model.
  out << "The procedures by model:\n\n| model | treatments | succeeded | fractures | ledges | FREEZEs | S2 exceeded | "
         "simulated [h] | max axial torque [mN·m] | max apical force [N] | largest task CPU | over budget | heap allocations |\n"
         "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|\n";
  for (const char* m : kPreclinicalModels) {
    int n = 0, ok = 0, fr = 0, le = 0, fz = 0, ex = 0;
    double t = 0, tq = 0, f = 0;
    std::vector<const SoakSpan*> spans;
    for (const SoakProcedure& p : soak.procedures) {
      if (p.model != m) continue;
      ++n;
      ok += p.success ? 1 : 0;
      fr += p.result.file_fractured ? 1 : 0;
      le += p.result.ledge ? 1 : 0;
      fz += p.result.verdict == firmware::Verdict::kFreeze ? 1 : 0;
      ex += firmware::s2ExceededInTruth(p.result) ? 1 : 0;
      t += p.simulated;
      tq = std::max(tq, p.result.max_true_axial_torque);
      f = std::max(f, p.result.max_apical_force);
      spans.push_back(&p.span);
    }
    if (n == 0) continue;
    out << "| " << m << " | " << n << " | " << ok << " | " << fr << " | " << le << " | " << fz << " | " << ex << " | "
        << fixed(t / 3600.0, 2)
        << " | " << fixed(tq * 1e3, 2) << " | " << fixed(f, 2) << " | " << largestTask(maxCpu(spans)) << " | "
        << sumOf(spans, [](const SoakSpan& s) { return overBudget(s); }) << " | " << heapCell(heapSum(spans)) << " |\n";
  }
  int listed = 0;
  for (const SoakProcedure& p : soak.procedures) {
    if (p.success) continue;
    if (listed++ == 0) out << "\nThe treatments that did not succeed, each with the command that reruns it alone:\n\n";
    out << "- #" << p.index << " " << p.model << ", " << p.motion << " at " << fixed(p.speed * 1e3, 2) << " mm/s: "
        << p.outcome << " (" << p.result.apex_signals << "/" << p.file_count << " files to their working length). `"
        << soakProcedureCommand(p) << "`\n";
  }
}

}  // namespace dentibot::experiments
