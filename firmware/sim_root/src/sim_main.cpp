// dentibot-sim: the controller against the simulated plant; `dentibot sim`
// runs this program. The simulator owns time: runs are deterministic from
// --seed and much faster than real time (--real-time paces them to the wall
// clock); --telemetry sends the records to a watcher.
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "dentibot/cli/options.h"
#include "dentibot/control/freeze_yield.h"
#include "dentibot/control/spatial.h"
#include "dentibot/firmware/canal_file.h"
#include "dentibot/firmware/sim_metrics.h"
#include "dentibot/firmware/sim_run.h"
#include "dentibot/firmware/telemetry_publisher.h"
#include "dentibot/fsm/safety_supervisor.h"
#include "dentibot/sim/canal_model.h"
#include "dentibot/sim/micro_ct.h"

namespace {

using namespace dentibot;

bool makeDirs(const std::string& path, std::string& why) {
  std::string partial;
  for (std::size_t i = 0; i <= path.size(); ++i) {
    if (i == path.size() || (path[i] == '/' && i > 0)) {
      partial = path.substr(0, i);
      if (mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST) {
        why = partial + ": " + std::strerror(errno);
        return false;
      }
    }
  }
  struct stat st {};
  if (stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    why = path + ": not a directory";
    return false;
  }
  return true;
}

// An output file whose every write is checked at close.
struct OutputFile {
  std::string path;
  std::FILE* f = nullptr;
  bool open(const std::string& p, std::string& why) {
    path = p;
    f = std::fopen(p.c_str(), "w");
    if (f == nullptr) why = p + ": " + std::strerror(errno);
    return f != nullptr;
  }
  // False (with the reason) when any write failed or the close did.
  bool close(std::string& why) {
    if (f == nullptr) return true;
    const bool write_error = std::ferror(f) != 0;
    const int err = errno;
    const bool closed = std::fclose(f) == 0;
    f = nullptr;
    if (write_error || !closed) {
      why = path + ": " + std::strerror(write_error ? err : errno);
      return false;
    }
    return true;
  }
};

void writeSummary(std::FILE* csv, std::FILE* md, const firmware::SimRunConfig& c, const firmware::SimRunResult& r) {
  const double sim_s = static_cast<double>(r.ticks) / c.inner_rate_hz;
  if (csv != nullptr) {
    std::fprintf(csv,
                 "scenario,scheme,speed_mm_s,duration_s,inner_hz,sensors,seed,ticks,rms_error_mm,max_error_mm,"
                 "rms_rotation_deg,max_rotation_deg,lag_estimate_mm,ptm_failures,verdict,freeze_reason,freeze_time_s,"
                 "tick_overruns,slips,task_overruns,telemetry_dropped,wall_s,realtime_factor,"
                 "path_offset_rms_mm,path_offset_max_mm,path_tilt_rms_deg,path_tilt_max_deg,max_true_depth_mm\n");
    std::uint32_t task_overruns = 0;
    for (const auto& t : r.executive.tasks) task_overruns += t.overruns;
    std::fprintf(csv, "%s,%s,%.2f,%.1f,%.0f,%s,%u,%llu,%.4f,%.4f,%.4f,%.4f,%.4f,%u,%s,%s,%.3f,%u,%u,%u,%llu,%.3f,%.1f,",
                 firmware::toString(c.scenario), control::toString(c.scheme), c.patient_speed * 1e3, c.duration,
                 c.inner_rate_hz, c.sensors == firmware::SensorRealism::kIdeal ? "ideal" : "realistic", c.seed,
                 static_cast<unsigned long long>(r.ticks), r.rms_translation_error * 1e3,
                 r.max_translation_error * 1e3, control::radToDeg(r.rms_rotation_error),
                 control::radToDeg(r.max_rotation_error), r.predicted_lag_error * 1e3, r.ptm_failures,
                 firmware::toString(r.verdict), firmware::toString(r.reason), r.freeze_time,
                 r.executive.tick_overruns, r.executive.slips, task_overruns,
                 static_cast<unsigned long long>(r.telemetry_dropped), r.wall_seconds, sim_s / r.wall_seconds);
    // Empty where the run is not a procedure on a canal.
    if (r.path_alignment) {
      std::fprintf(csv, "%.4f,%.4f,%.4f,%.4f,%.4f\n", r.rms_path_offset * 1e3, r.max_path_offset * 1e3,
                   control::radToDeg(r.rms_path_tilt), control::radToDeg(r.max_path_tilt), r.max_true_depth * 1e3);
    } else {
      std::fprintf(csv, ",,,,\n");
    }
  }
  std::FILE* outs[] = {stdout, md};
  for (std::FILE* f : outs) {
    if (f == nullptr) continue;
    if (f == md) std::fprintf(f, "# dentibot sim: summary\n\n");
    std::fprintf(f, "| quantity | value |\n|---|---|\n");
    std::fprintf(f, "| scenario, scheme | %s, %s |\n", firmware::toString(c.scenario), control::toString(c.scheme));
    std::fprintf(f, "| patient speed | %.2f mm/s |\n| simulated | %.1f s at %.0f Hz (%llu ticks) |\n",
                 c.patient_speed * 1e3, sim_s, c.inner_rate_hz, static_cast<unsigned long long>(r.ticks));
    std::fprintf(f, "| sensors, seed | %s, %u |\n", c.sensors == firmware::SensorRealism::kIdeal ? "ideal" : "realistic",
                 c.seed);
    const firmware::CalibrationErrors& e = r.calibration;
    std::fprintf(f, "| rig | %s |\n",
                 c.rig == firmware::RigBuild::kDesign ? "built to the drawings; the controller given the drawings"
                                                      : "built within tolerances, calibrated (docs/calibration.md)");
    std::fprintf(f, "| calibration error: TCP (tip, axis; largest pivot residual) | %.3f mm, %.3f deg; %.3f mm |\n",
                 e.tcp_tip * 1e3, control::radToDeg(e.tcp_axis), e.tcp_residual_max * 1e3);
    std::fprintf(f, "| calibration error: pots (length at mid-stroke, scale; largest fit residual) | %.3f mm, %.3f %%; %.3f mm |\n",
                 e.pot_length_max * 1e3, e.pot_scale_max * 1e2, e.pot_residual_max * 1e3);
    std::fprintf(f, "| calibration error: image registration (canal entrance, axis; FRE) | %.3f mm, %.3f deg; %.3f mm |\n",
                 e.registration_entrance * 1e3, control::radToDeg(e.registration_axis), e.registration_fre * 1e3);
    std::fprintf(f, "| calibration error: sensor mounting angle | %.3f deg |\n", control::radToDeg(e.mount_angle));
    if (r.path_alignment) {
      // A procedure: the file advances into the canal, so it is judged
      // against the canal's path, not against its start pose.
      std::fprintf(f, "| true alignment across the canal path (file axis at the entrance) | RMS %.3f mm, max %.3f mm |\n",
                   r.rms_path_offset * 1e3, r.max_path_offset * 1e3);
      std::fprintf(f, "| true tilt from the canal's entrance axis | RMS %.3f deg, max %.3f deg |\n",
                   control::radToDeg(r.rms_path_tilt), control::radToDeg(r.max_path_tilt));
      std::fprintf(f, "| deepest true tip along the path | %.2f mm of %.2f mm |\n", r.max_true_depth * 1e3,
                   c.canal->length_mm);
      std::fprintf(f, "| S3 (alignment across the path <= 2 mm at every tick) | %s |\n",
                   r.max_path_offset <= 2e-3 ? "met" : "NOT met");
    } else {
      std::fprintf(f, "| true tracking error (tooth in file frame vs start) | RMS %.3f mm, max %.3f mm |\n",
                   r.rms_translation_error * 1e3, r.max_translation_error * 1e3);
      std::fprintf(f, "| true rotation error | RMS %.3f deg, max %.3f deg |\n", control::radToDeg(r.rms_rotation_error),
                   control::radToDeg(r.max_rotation_error));
      std::fprintf(f, "| P-loop lag estimate v / k_p | %.3f mm |\n", r.predicted_lag_error * 1e3);
      std::fprintf(f, "| S3 (error <= 2 mm at every tick) | %s |\n", r.max_translation_error <= 2e-3 ? "met" : "NOT met");
    }
    std::fprintf(f, "| canal | %s |\n", c.canal != nullptr ? c.canal->name : "none (free air)");
    std::fprintf(f, "| mean abs contact wrench on the file | %.4f %.4f %.4f N, %.3f %.3f %.3f mN*m |\n",
                 r.mean_abs_wrench[0], r.mean_abs_wrench[1], r.mean_abs_wrench[2], r.mean_abs_wrench[3] * 1e3,
                 r.mean_abs_wrench[4] * 1e3, r.mean_abs_wrench[5] * 1e3);
    std::fprintf(f, "| PTM solves not converged | %u |\n", r.ptm_failures);
    std::fprintf(f, "| verdict at the end | %s (%s) |\n", firmware::toString(r.verdict), firmware::toString(r.reason));
    if (c.freeze_yield) {
      std::fprintf(f, "| after a FREEZE | the arm yields to a load beyond %.1f N on the file (docs/freeze-yield.md) |\n",
                   control::FreezeYieldConfig{}.force_threshold);
    } else {
      std::fprintf(f, "| after a FREEZE | the arm holds against any load (--freeze-yield off) |\n");
    }
    if (c.procedure) {
      const fsm::SupervisorConfig d;
      if (c.file_fracture_check) {
        std::fprintf(f,
                     "| the fracture check | FREEZE on a cutting file loaded with %.2f mN*m and %.2f N for %d ticks that "
                     "lets go of both (docs/fracture.md) |\n",
                     (c.fracture_loaded_torque >= 0 ? c.fracture_loaded_torque : d.fracture_loaded_torque) * 1e3,
                     d.fracture_loaded_push, d.fracture_loaded_ticks);
      } else {
        std::fprintf(f, "| the fracture check | off (--fracture-check off) |\n");
      }
    }
    std::fprintf(f, "| ticks with an HRC verdict | %llu |\n", static_cast<unsigned long long>(r.hrc_ticks));
    char spin[32];
    if (c.procedure) {
      std::snprintf(spin, sizeof spin, "speed set by the procedure");
    } else {
      std::snprintf(spin, sizeof spin, "%.0f rpm", c.file_speed_rpm);
    }
    std::fprintf(f, "| file | %s, %s; fractured %s, ledge %s; %.4f mm^3 cut; max |cutting torque| %.3f mN*m |\n",
                 c.file_size != nullptr ? c.file_size->name : "generic", spin, r.file_fractured ? "yes" : "no",
                 r.ledge ? "yes" : "no", r.removed_volume * 1e9, r.max_abs_cutting_torque * 1e3);
    std::fprintf(f, "| max S3 speed judged (the pose estimator's, less %.0f sigma; while the loop tracks the tooth, up to a FREEZE) | %.3f mm/s, %.3f deg/s |\n",
                 c.patient_speed_sigmas >= 0 ? c.patient_speed_sigmas : firmware::ControllerConfig{}.patient_speed_sigmas,
                 r.max_patient_speed_estimate * 1e3,
                 control::radToDeg(r.max_patient_angular_speed_estimate));
    if (r.estimate_ticks > 0) {
      std::fprintf(f,
                   "| true tooth-pose error of the estimates from %.0f s on (RMS / max): Kalman estimator%s | %.3f / %.3f mm, "
                   "%.3f / %.3f deg |\n",
                   firmware::SimMetrics::kEstimateSettle,
                   c.pose_estimator.measurement == control::StringMeasurement::kPtmPose
                       ? (c.loop_on_estimator ? " (on the PTM's pose; what the loop follows)" : " (on the PTM's pose)")
                       : (c.loop_on_estimator ? " (what the loop follows)" : ""),
                   r.estimator_error.rms_translation * 1e3,
                   r.estimator_error.max_translation * 1e3, control::radToDeg(r.estimator_error.rms_rotation),
                   control::radToDeg(r.estimator_error.max_rotation));
      std::fprintf(f, "| ... alpha-beta tracker%s | %.3f / %.3f mm, %.3f / %.3f deg |\n",
                   c.loop_on_estimator ? "" : " (what the loop follows)", r.tracker_error.rms_translation * 1e3, r.tracker_error.max_translation * 1e3,
                   control::radToDeg(r.tracker_error.rms_rotation), control::radToDeg(r.tracker_error.max_rotation));
      std::fprintf(f, "| ... raw PTM pose | %.3f / %.3f mm, %.3f / %.3f deg |\n", r.ptm_error.rms_translation * 1e3,
                   r.ptm_error.max_translation * 1e3, control::radToDeg(r.ptm_error.rms_rotation),
                   control::radToDeg(r.ptm_error.max_rotation));
      std::fprintf(f, "| peak patient speed, true / Kalman estimate | %.3f / %.3f mm/s, %.3f / %.3f deg/s (mean NIS %.2f) |\n",
                   r.peak_true_speed * 1e3, r.peak_estimator_speed * 1e3, control::radToDeg(r.peak_true_angular_speed),
                   control::radToDeg(r.peak_estimator_angular_speed), r.mean_estimator_nis);
      std::fprintf(f, "| largest sum of the estimator's innovations over %d updates | %.1f (the supervisor's limit %s) |\n",
                   firmware::ControllerApp::kInnovationWindow, r.max_innovation_sum,
                   c.ptm_consistency_check ? std::to_string(std::lround(fsm::SupervisorConfig{}.ptm_innovation_limit)).c_str()
                                           : "off");
    }
    std::fprintf(f, "| executive | %u tick overruns, %u slips |\n", r.executive.tick_overruns, r.executive.slips);
    std::fprintf(f, "| wall clock | %.2f s (%.0f x real time) |\n", r.wall_seconds, sim_s / r.wall_seconds);
  }
}

}  // namespace

int main(int argc, char** argv) {
  firmware::SimRunConfig cfg;
  cfg.progress = stdout;
  std::string out_dir, scenario = "alignment", scheme = "c", canal = "none", canal_file, files, wall = "resin";
  double speed_mm_s = 2.5, kf = -1, ka = -1;
  // `dentibot sim ...` passes "sim" through; accept it as the first word.
  std::vector<char*> args(argv, argv + argc);
  if (args.size() > 1 && std::strcmp(args[1], "sim") == 0) args.erase(args.begin() + 1);

  CLI::App app{
      "dentibot sim: the controller under its cyclic executive against the simulated plant (arm, patient,\n"
      "string pots through their ADC, the ATI board on a simulated CAN link, the file in free air or in a canal),\n"
      "the simulator owning time.",
      "dentibot sim"};
  app.add_option("--scenario", scenario,
                 "alignment (the slanted circle of SPEC 11.3) | static | ramp (the 1-D platform of SPEC 11.1: --speed along x\n"
                 "of the file frame for 10 s from t = 1 s) | random (bounded by --speed, 1 deg/s)")
      ->check(CLI::IsMember({"alignment", "static", "ramp", "random"}))
      ->capture_default_str();
  app.add_option("--scheme", scheme, "control scheme a | b | c (a and b react to contact only)")
      ->check(CLI::IsMember({"a", "b", "c"}))
      ->capture_default_str();
  app.add_flag("--procedure", cfg.procedure,
               "run the procedure of SPEC 8 (state machine, handpiece, a simulated dentist) instead of the fixed scheme");
  app.add_option("--speed", speed_mm_s, "mean patient speed, mm/s")->check(cli::Number(0.01, 50.0))->capture_default_str();
  cli::addDuration(app, cfg.duration, 86400.0);
  cli::addSeed(app, cfg.seed);
  cli::addInnerRate(app, cfg.inner_rate_hz);
  bool ideal = false;
  cli::addSensors(app, ideal);
  bool design_rig = false;
  cli::addRig(app, design_rig);
  auto* canal_opt = app.add_option("--canal", canal, "none (file in free air) | A1..A5 | B1..B5 | L1 (the 1-D platform's hole)")
                        ->capture_default_str();
  app.add_option("--canal-file", canal_file, "the first canal model in this file (docs/canal-models.md)")->excludes(canal_opt);
  cli::addInsertionDepth(app, cfg.insertion_depth);
  cli::addFlexibilityGain(app, kf);
  app.add_option("--ka", ka, "admittance gain k_a on x and y (default 0.8, as published)")->check(cli::Number(0, 10));
  app.add_option("--file", files,
                 "SX | S1 | S2 | F1 | F2 | F3 (default: a generic 0.3 -> 1.2 mm file); with --procedure a comma-separated\n"
                 "sequence (S1,S2,F1) of up to six, one round per file");
  app.add_option("--spin", cfg.file_speed_rpm, "constant handpiece speed, + cutting direction, rpm")
      ->check(cli::Number(-1000, 1000));
  cli::addOnOff(app, "--lateral-schedule", cfg.lateral_gain_schedule,
                "procedure: the lateral admittance gain lowered with the depth (off: the published gain)");
  app.add_option("--ledge-at", cfg.ledge_at,
                 "procedure: a ledge forms at the file tip's depth at the first moment from this time (s) on that\n"
                 "the file turns forward in the canal (docs/fracture.md)")
      ->check(cli::Number(0.0, 86400.0));
  app.add_option("--wall", wall, "resin (the training blocks of SPEC 11.4) | dentin")
      ->check(CLI::IsMember({"resin", "dentin"}))
      ->capture_default_str();
  cli::addPoseFilter(app, cfg.pose_filter_theta);
  cli::addLoopPose(app, cfg.loop_on_estimator);
  bool string_cells = cfg.pose_estimator.measurement == control::StringMeasurement::kStringCells;
  cli::addStringMeasurement(app, string_cells);
  cli::addSideFriction(app, cfg.side_friction_in_chain);
  cli::addReversePrediction(app, cfg.torque_prediction_horizon);
  cli::addOnOff(app, "--deadband", cfg.admittance_deadband, "admittance input dead-band (off: the published filter alone)");
  cli::addOnOff(app, "--apical-hold", cfg.apical_hold,
                "scheme c without a feed force: the z admittance takes the file no deeper than the feed had\n"
                "(on by default: docs/control-gains.md; off: the published filter)");
  cli::addOnOff(app, "--tooth-feedforward", cfg.tooth_feedforward,
                "scheme c: the tooth's estimated velocity added to the position loop's twist\n"
                "(off by default, the published PD alone: docs/control-gains.md says why)");
  cli::addOnOff(app, "--stop-feed-at-file", cfg.stop_feed_at_file,
                "scheme c: a feed stops where the file is, not where the command had run ahead of it\n"
                "(on by default: docs/control-gains.md)");
  cli::addOnOff(app, "--speed-check", cfg.patient_speed_check,
                "the supervisor's S3 patient-speed freeze (on by default: docs/pose-estimator.md)");
  cli::addSpeedTolerance(app, cfg.patient_speed_tolerance);
  cli::addSpeedSigmas(app, cfg.patient_speed_sigmas);
  cli::addOnOff(app, "--fracture-check", cfg.file_fracture_check,
                "procedure: the supervisor's file-fracture FREEZE (on by default: docs/fracture.md)");
  cli::addFractureLoadedTorque(app, cfg.fracture_loaded_torque);
  cli::addOnOff(app, "--ledge-check", cfg.ledge_check,
                "procedure: the supervisor's FREEZE on a file pushed back with nothing cut, a tip on a ledge\n"
                "(on by default: docs/fracture.md)");
  cli::addOnOff(app, "--ptm-consistency", cfg.ptm_consistency_check,
                "the supervisor's FREEZE on the PTM's inconsistency with the jaw's motion (on by default: docs/pose-estimator.md)");
  cli::addOnOff(app, "--freeze-yield", cfg.freeze_yield,
                "after a FREEZE the arm yields to a load growing on the file (on by default: docs/freeze-yield.md)");
  app.add_option("--out", out_dir, "write DIR/trace.csv (per tick), DIR/summary.csv and DIR/summary.md");
  std::string canal_scan;
  app.add_option("--canal-scan", canal_scan,
                 "scan the canal before and after the run with the simulated micro-CT (sim/micro_ct.h): DIR/before and\n"
                 "DIR/after, 16-bit PNG stacks of 20 um voxels for `dentibot-canal compare` (docs/canal-pipeline.md)");
  std::vector<std::string> telemetry_to;
  int telemetry_every = 1;
  app.add_option("--telemetry", telemetry_to,
                 "send the telemetry records (docs/telemetry.md) over UDP to HOST:PORT (repeatable; dentibot-telemetry\n"
                 "shows them)");
  app.add_option("--telemetry-every", telemetry_every, "one telemetry record every N ticks")
      ->check(cli::Number(1, 1000))
      ->capture_default_str();
  firmware::SimBlackBox black_box;
  app.add_option("--blackbox", black_box.path,
                 "record every tick's inputs and outputs to FILE (docs/blackbox.md; never overwrites a file);\n"
                 "`dentibot replay FILE` reruns the controller on them");
  app.add_option("--blackbox-fsync", black_box.fsync_period_s, "seconds between the black box's syncs to disk")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  app.add_flag("--real-time", cfg.real_time,
               "pace the run to the wall clock (one simulated second a second), for watching it live");
  app.footer("Exit status: 0 the run ended without a FREEZE, 1 after a FREEZE, 2 bad usage, 3 an output could not be written\n(or the black box lost records).");

  static sim::CanalModel loaded;
  return cli::runProgram(app, static_cast<int>(args.size()), args.data(), [&]() -> int {
    const auto usage = [](const std::string& m) {
      std::fprintf(stderr, "dentibot sim: %s\n(dentibot sim --help lists the options)\n", m.c_str());
      return 2;
    };
    cfg.patient_speed = speed_mm_s * 1e-3;
    cfg.pose_estimator.measurement =
        string_cells ? control::StringMeasurement::kStringCells : control::StringMeasurement::kPtmPose;
    cfg.scenario = scenario == "static" ? firmware::Scenario::kStatic
                   : scenario == "ramp" ? firmware::Scenario::kLinearRamp
                   : scenario == "random" ? firmware::Scenario::kRandom
                                          : firmware::Scenario::kAlignmentCircle;
    cfg.scheme = scheme == "a" ? control::ControlScheme::kAdmittanceOnly
                 : scheme == "b" ? control::ControlScheme::kAdmittanceFlexibility
                                 : control::ControlScheme::kHybrid;
    cfg.sensors = ideal ? firmware::SensorRealism::kIdeal : firmware::SensorRealism::kRealistic;
    cfg.rig = design_rig ? firmware::RigBuild::kDesign : firmware::RigBuild::kToleranced;
    cfg.wall = wall == "dentin" ? firmware::WallMaterial::kDentin : firmware::WallMaterial::kResinBlock;
    if (kf >= 0) cfg.k_f = kf * 1e3;
    if (ka >= 0) cfg.k_a_lateral = ka;
    if (!canal_file.empty()) {
      char why[512];
      if (!firmware::loadCanalFile(canal_file.c_str(), loaded, why, sizeof why)) return usage("--canal-file: " + std::string(why));
      cfg.canal = &loaded;
    } else if (canal != "none" && (cfg.canal = sim::findCanalModel(canal.c_str())) == nullptr) {
      return usage("--canal: unknown canal model \"" + canal + "\" (A1..A5, B1..B5, L1 or none)");
    }
    if (!files.empty()) {
      cfg.dentist.file_count = 0;
      std::size_t start = 0;
      for (;;) {
        const std::size_t comma = files.find(',', start);
        const std::string name = files.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        const sim::FileSize* f = sim::findFileSize(name.c_str());
        if (f == nullptr) return usage("--file: \"" + name + "\" is not a file size (SX, S1, S2, F1, F2, F3)");
        if (cfg.dentist.file_count >= static_cast<int>(cfg.dentist.files.size())) {
          return usage("--file: at most six files in a sequence");
        }
        cfg.dentist.files[static_cast<std::size_t>(cfg.dentist.file_count++)] = f;
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
      cfg.file_size = cfg.dentist.files[0];
      if (cfg.dentist.file_count == 1) cfg.dentist.file_count = 0;  // one round with the plant's file
    }
    if (!canal_scan.empty()) {
      if (cfg.canal == nullptr) return usage("--canal-scan: needs a canal (--canal or --canal-file)");
      for (const char* which : {"/before", "/after"}) {
        struct stat st {};
        if (stat((canal_scan + which).c_str(), &st) == 0) {
          return usage("--canal-scan: " + canal_scan + which + " exists already (a scan is never overwritten)");
        }
      }
    }
    std::vector<firmware::TelemetryDestination> destinations;
    for (const std::string& t : telemetry_to) {
      firmware::TelemetryDestination d;
      d.every = static_cast<std::uint16_t>(telemetry_every);
      char err[160];
      if (!drivers::parseUdpEndpoint(t.c_str(), d.endpoint, err, sizeof err)) return usage("--telemetry: " + std::string(err));
      destinations.push_back(d);
    }
    firmware::TelemetryPublisher publisher;
    OutputFile trace, csv, md;
    std::string why;
    if (!publisher.open(destinations, why)) {
      std::fprintf(stderr, "dentibot sim: %s\n", why.c_str());
      return 3;
    }
    if (publisher.active()) cfg.telemetry = &publisher;
    if (!black_box.path.empty()) {
      struct stat st {};
      if (stat(black_box.path.c_str(), &st) == 0) {
        return usage("--blackbox: " + black_box.path + " exists already (a record is never overwritten)");
      }
      black_box.producer = "dentibot sim";
      for (std::size_t i = 1; i < args.size(); ++i) black_box.producer += std::string(" ") + args[i];
      cfg.black_box = &black_box;
    }
    if (!out_dir.empty()) {
      if (!makeDirs(out_dir, why) || !trace.open(out_dir + "/trace.csv", why) || !csv.open(out_dir + "/summary.csv", why) ||
          !md.open(out_dir + "/summary.md", why)) {
        std::fprintf(stderr, "dentibot sim: --out: %s\n", why.c_str());
        return 3;
      }
      cfg.trace_csv = trace.f;
    }
    std::printf("dentibot sim: %s, scheme %s, patient %.2f mm/s, %.0f s at %.0f Hz, %s sensors, seed %u\n",
                firmware::toString(cfg.scenario), control::toString(cfg.scheme), cfg.patient_speed * 1e3, cfg.duration,
                cfg.inner_rate_hz, cfg.sensors == firmware::SensorRealism::kIdeal ? "ideal" : "realistic", cfg.seed);
    const firmware::SimRunResult r = firmware::runSimulation(cfg);
    if (!r.calibration_ok) {
      std::fprintf(stderr, "dentibot sim: the rig's calibration failed (%s); the run did not start\n", r.calibration_failure);
      return 3;
    }
    if (cfg.black_box != nullptr && !black_box.opened) {
      std::fprintf(stderr, "dentibot sim: --blackbox: %s\n", black_box.error.c_str());
      return 3;
    }
    if (r.ticks == 0) {
      std::fprintf(stderr, "dentibot sim: the run simulated no tick (--duration %g s at %.0f Hz)\n", cfg.duration,
                   cfg.inner_rate_hz);
      return 2;
    }
    std::printf("\n");
    writeSummary(csv.f, md.f, cfg, r);
    std::printf("verdict changes:\n");
    for (int k = 0; k < r.verdict_changes && k < static_cast<int>(r.verdict_log.size()); ++k) {
      const firmware::VerdictChange& v = r.verdict_log[static_cast<std::size_t>(k)];
      std::printf("  %8.2f s  %-6s (%s)\n", v.t, firmware::toString(v.verdict), firmware::toString(v.reason));
    }
    if (r.verdict_changes == 0) std::printf("  none: OK throughout\n");
    if (cfg.procedure) {
      std::printf("state timeline:\n");
      for (int k = 0; k < r.timeline_count && k < static_cast<int>(r.timeline.size()); ++k) {
        const firmware::StateChange& c = r.timeline[static_cast<std::size_t>(k)];
        std::printf("  %8.2f s  %-16s -> %-16s  (%s, depth %.2f mm)\n", c.t, fsm::toString(c.from), fsm::toString(c.to),
                    fsm::toString(c.transition), c.depth * 1e3);
      }
      if (r.first_apex_warning >= 0) std::printf("  %8.2f s  apex warning (tip within 1 mm of the canal length)\n", r.first_apex_warning);
      if (r.treatment_ended_at >= 0) std::printf("  %8.2f s  treatment ended by the dentist\n", r.treatment_ended_at);
      if (r.fracture_time >= 0) std::printf("  %8.2f s  the file FRACTURED (plant)\n", r.fracture_time);
      if (r.ledge_time >= 0) {
        std::printf("  %8.2f s  a LEDGE formed (plant), the tip %.2f mm deep\n", r.ledge_time, r.ledge_depth * 1e3);
      }
      std::printf("final state %s; %d reverse events; max apical force %.2f N; max axial torque %.2f mN*m; deepest tip "
                  "%.2f mm; file %s%s\n",
                  fsm::toString(r.final_state), r.reverse_events, r.max_apical_force, r.max_true_axial_torque * 1e3,
                  r.max_true_depth * 1e3,
                  r.file_fractured ? "FRACTURED" : "intact", r.ledge ? ", LEDGE" : "");
    }
    bool written = true;
    for (OutputFile* f : {&trace, &csv, &md}) {
      std::string w;
      if (!f->close(w)) {
        std::fprintf(stderr, "dentibot sim: writing %s\n", w.c_str());
        written = false;
      }
    }
    for (std::size_t i = 0; i < publisher.streamCount(); ++i) {
      const firmware::TelemetryStreamCounters tc = publisher.counters(i);
      std::printf("telemetry to %s:%u: %llu sent, %llu dropped, %llu failed\n", publisher.endpoint(i).host,
                  static_cast<unsigned>(publisher.endpoint(i).port), static_cast<unsigned long long>(tc.sent),
                  static_cast<unsigned long long>(tc.dropped), static_cast<unsigned long long>(tc.failed));
    }
    if (cfg.black_box != nullptr) {
      std::printf("black box %s: %llu ticks recorded, %llu lost\n", black_box.path.c_str(),
                  static_cast<unsigned long long>(black_box.written), static_cast<unsigned long long>(black_box.dropped));
      if (black_box.dropped > 0) written = false;
    }
    if (!canal_scan.empty()) {
      // The canal as the run found it and as it left it, scanned alike.
      sim::ToothPhantom tooth, shaped;
      tooth.canal = *cfg.canal;
      shaped = tooth;
      shaped.radius_samples.assign(r.shaped_radius.begin(), r.shaped_radius.end());
      shaped.fitAccessCavity();  // one tooth, its cavity wider than the shaped canal's orifice
      tooth.access_radius = shaped.access_radius;
      sim::ScannerConfig scanner;
      scanner.seed = cfg.seed;
      std::string err;
      if (!makeDirs(canal_scan, err) || !sim::writePngStack(tooth, scanner, canal_scan + "/before", err)) {
        std::fprintf(stderr, "dentibot sim: --canal-scan: %s\n", err.c_str());
        return 3;
      }
      scanner.seed = cfg.seed + 1;
      if (!sim::writePngStack(shaped, scanner, canal_scan + "/after", err)) {
        std::fprintf(stderr, "dentibot sim: --canal-scan: %s\n", err.c_str());
        return 3;
      }
      std::printf("canal scanned before and after: %s/before, %s/after (plant: %.4f -> %.4f mm^3, ratio %.4f)\n"
                  "  dentibot-canal compare %s/before %s/after --spacing %.3f %.3f %.3f\n",
                  canal_scan.c_str(), canal_scan.c_str(), r.canal_volume_before * 1e9, r.canal_volume_after * 1e9,
                  r.canal_volume_after / r.canal_volume_before, canal_scan.c_str(), canal_scan.c_str(), scanner.voxel * 1e3,
                  scanner.voxel * 1e3, scanner.voxel * 1e3);
    }
    if (!written) return 3;
    if (!out_dir.empty()) std::printf("\nwrote %s/trace.csv, summary.csv, summary.md\n", out_dir.c_str());
    return r.verdict == firmware::Verdict::kFreeze ? 1 : 0;
  });
}
