// dentibot-experiments: the evaluation protocols of SPEC 11.1-11.3 run in
// simulation; each writes CSV, a Markdown table and PNG plots (gnuplot)
// into --out DIR, with the per-run traces in DIR/traces/.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "experiments.h"
#include "dentibot/control/lateral_force_loop.h"
#include "dentibot/firmware/controller_app.h"
#include "dentibot/firmware/sim_metrics.h"
#include "dentibot/cli/options.h"
#include "report_output.h"
#ifdef DENTIBOT_HEAP_COUNTER
#include "heap_counter.h"
#endif

using namespace dentibot;
using namespace dentibot::experiments;

namespace {

const char* kCommands = R"(Commands:
  alignment     SPEC 11.3: schemes a, b, c x patient speeds 1.5, 2.0, 2.5 mm/s on the
                slanted circle, the file sitting in the canal; alignment.csv (one row
                per scheme and speed: RMS error per axis, mean |wrench| per axis),
                alignment.md, alignment_*.png
  params        SPEC 11.1: the 1-D platform ramp (13.3 mm/s for 10 s) against the
                file in the straight hole L1: k_a sweep at 12 mm, k_f sweep at depth 0,
                depths 12/9/6/3/0 mm without and with the compensator; params.csv,
                params.md, params_*.png
  ptm-accuracy  SPEC 11.2: 15 mm strokes per axis, a helix spanning S1, 6 deg / 15 s
                sinusoids; the simulated pots, ADC, pot driver and PTM solver against
                the true anchor pose; ptm_accuracy.csv, .md, .png
  preclinical   SPEC 11.4: the full procedure on A1-A5 (SX, S1, S2) and B1-B5 (SX ... F3),
                the patient on the circle, a simulated dentist; preclinical.csv, .md,
                preclinical_A1.png (force, torque, state over time)
  calibration   the rig's calibrations (TCP pivot, pots' jig, image registration, gravity)
                on ten seeds from --seed: each one's error against the plant's truth, and
                the alignment circle on the rig as drawn and as calibrated; calibration.csv, .md
  estimator     the Kalman patient-pose estimator in the alignment scenario (scheme c,
                A1, 6 mm) at 1.5, 2.0, 2.5 mm/s, seeds --seed .. +4, on the rig as drawn
                and as calibrated, against the plant's truth beside the alpha-beta tracker
                and the raw PTM pose; then a sweep of its motion model; estimator.csv, .md
  file-stiffness
                the plant's file as a cantilever from the chuck: the lateral stiffness at
                the canal entrance for insertion depths 0-12 mm, SPEC 6's uniform 0.6 mm
                section against each file's tapered one, and the outer loop's gain per
                sample at the published gains; file_stiffness.csv, .md
  faults        a seeded campaign of --count faults injected at the device seams; faults.csv
                (one row per fault), faults.md (per class)
  obstruction   the canal obstruction at ramps of 0.05 to 1 mN·m per ms, ten procedure runs
                each from --seed: the reaction chain and the peak torque in the plant's
                truth; obstruction.csv, .md
  soak          --hours of one controller tracking the jaw without a restart, and randomized
                treatments (A1-B5, circle or random motion, 1.5-2.5 mm/s) back to back for as
                long: each task's CPU time against its budget, heap allocations after start-up,
                errors hour by hour, fractures; soak.md, soak_hours.csv, soak_procedures.csv,
                soak.png
  all           alignment, params, ptm-accuracy, preclinical and calibration into DIR
Exit status: 0 done, 2 bad usage, 3 an output could not be written.)";

struct Options {
  std::string cmd, out;
  std::uint32_t seed = 1;
  firmware::SensorRealism sensors = firmware::SensorRealism::kRealistic;
  double duration = 60.0, depth_mm = 6.0, kf_N_mm = -1.0, pose_filter = 0.9;
  const sim::CanalModel* canal = nullptr;
  bool plots = true;
  int count = 1000;
  double reverse_prediction_s = -1.0;  // < 0: the controller's default (35 ms)
  double fracture_loaded_torque = -1.0;  // N*m; < 0: the supervisor's default
  double speed_tolerance = -1.0;       // < 0: the supervisor's default
  double hours = 24.0;
  int threads = 2;
  bool fracture_check = true;
  bool ptm_consistency = true;
  bool freeze_yield = true;
  LoopVariant variant;
  double after = FaultCampaignOptions{}.run_after;
  int only = -1;
  firmware::FileSection file_section = firmware::FileSection::kSpecUniform;
};

[[noreturn]] void fail(const std::string& m) {
  std::cerr << "dentibot-experiments: " << m << "\n(see --help)\n";
  std::exit(2);
}

[[noreturn]] void failOutput(const std::string& m) {
  std::cerr << "dentibot-experiments: cannot write: " << m << "\n";
  std::exit(3);
}

void writeFile(const Options& o, const std::string& name, const std::string& text) {
  std::string why;
  if (!dentibot::tools::writeTextFile(o.out + "/" + name, text, why)) failOutput(why);
}

void gnuplot(const Options& o, const std::string& script_name, const std::string& script) {
  if (!dentibot::tools::writeGnuplotScript(o.out, script_name, script, o.plots)) failOutput(o.out + "/" + script_name);
}

Progress printer() {
  return [](const std::string& line) {
    std::cout << "  " << line << "\n" << std::flush;
  };
}

std::string commandLine(const Options& o, const std::string& cmd) {
  std::ostringstream s;
  s << "dentibot-experiments " << cmd << " --out " << o.out;
  if (o.seed != 1) s << " --seed " << o.seed;
  if (o.sensors == firmware::SensorRealism::kIdeal) s << " --sensors ideal";
  if ((cmd == "soak" || cmd == "faults" || cmd == "preclinical") && !o.fracture_check) s << " --fracture-check off";
  if ((cmd == "soak" || cmd == "faults" || cmd == "preclinical") && o.fracture_loaded_torque >= 0) {
    s << " --fracture-loaded-torque " << o.fracture_loaded_torque * 1e3;
  }
  if (cmd == "faults" && !o.ptm_consistency) s << " --ptm-consistency off";
  if ((cmd == "faults" || cmd == "preclinical") && !o.freeze_yield) s << " --freeze-yield off";
  // The loop variant's options, where the command takes them.
  const LoopVariant& v = o.variant;
  if (cmd == "alignment" || cmd == "faults" || cmd == "preclinical" || cmd == "obstruction" || cmd == "soak") {
    s << variantOptions(v);
  } else if (cmd == "params") {
    LoopVariant plant_only;  // params takes the plant's option alone
    plant_only.side_friction_in_chain = v.side_friction_in_chain;
    s << variantOptions(plant_only);
  }
  if ((cmd == "params" || cmd == "preclinical") && o.file_section == firmware::FileSection::kTapered) {
    s << " --file-section tapered";
  }
  if (cmd == "preclinical" && o.speed_tolerance >= 0) s << " --speed-tolerance " << o.speed_tolerance;
  if (cmd == "faults" && o.after != FaultCampaignOptions{}.run_after) s << " --after " << o.after;
  if (cmd == "soak" && o.hours != 24.0) s << " --hours " << o.hours;
  if (cmd == "soak" && o.threads != 2) s << " --threads " << o.threads;
  if (cmd == "estimator" && o.duration != 60.0) s << " --duration " << o.duration;
  if (cmd == "estimator" && o.variant.string_cells != LoopVariant{}.string_cells) {
    s << (o.variant.string_cells ? " --string-measurement cells" : " --string-measurement pose");
  }
  if ((cmd == "preclinical" || cmd == "faults" || cmd == "soak") && o.reverse_prediction_s >= 0) {
    s << " --reverse-prediction " << o.reverse_prediction_s * 1e3;
  }
  if (cmd == "alignment") {
    if (o.duration != 60.0) s << " --duration " << o.duration;
    if (o.canal != nullptr) s << " --canal " << o.canal->name;
    if (o.depth_mm != 6.0) s << " --depth " << o.depth_mm;
    if (o.kf_N_mm >= 0) s << " --kf " << o.kf_N_mm;
    if (o.pose_filter != 0.9) s << " --pose-filter " << (o.pose_filter == 0.0 ? std::string("off") : std::to_string(o.pose_filter));
  }
  return s.str();
}

// Trace columns (firmware/src/sim_run.cpp): 1 t, 6-8 true translation error
// [mm], 9-11 true rotation error [deg], 32-34 force [N].
const char* kTranslationNorm = "(sqrt($6**2+$7**2+$8**2))";
const char* kRotationNorm = "(sqrt($9**2+$10**2+$11**2))";

void alignment(const Options& o) {
  AlignmentOptions a;
  a.duration = o.duration;
  a.depth = o.depth_mm * 1e-3;
  a.canal = o.canal;
  a.k_f = o.kf_N_mm >= 0 ? o.kf_N_mm * 1e3 : -1.0;
  a.pose_filter_theta = o.pose_filter;
  a.variant = o.variant;
  a.seed = o.seed;
  a.sensors = o.sensors;
  a.trace_dir = o.out + "/traces";
  std::cout << "alignment: " << a.schemes.size() * a.speeds.size() << " runs of " << a.duration << " s\n";
  const std::vector<ClosedLoopRun> runs = runAlignment(a, printer());
  std::ostringstream csv, md;
  writeAlignmentCsv(csv, runs);
  writeFile(o, "alignment.csv", csv.str());
  md << "# Robot-patient alignment (SPEC 11.3), simulated\n\n`" << commandLine(o, "alignment") << "`\n\n"
     << "Canal " << runs.front().config.canal->name << ", file " << o.depth_mm << " mm deep, "
     << (o.sensors == firmware::SensorRealism::kIdeal ? "ideal" : "realistic") << " sensors, seed " << o.seed << ", "
     << o.duration << " s per run. Errors: RMS of the true tooth-pose error in {F} per axis (rotation "
     << "vector components for phi, psi, theta); forces: mean |contact wrench| on the file per axis, from the "
     << "plant.\n\n";
  writeAlignmentMarkdown(md, runs);
  writeFile(o, "alignment.md", md.str());
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1500,900\nset datafile separator ','\nset key top left\nset grid\n";
  for (const char* what : {"translation", "rotation"}) {
    const bool tr = std::string(what) == "translation";
    gp << "set output 'alignment_" << what << ".png'\nset multiplot layout 1,3 title 'Alignment: true "
       << what << " error'\n";
    for (const char* scheme : {"a", "b", "c"}) {
      gp << "set title 'scheme " << scheme << "'\nset xlabel 't [s]'\nset ylabel '" << (tr ? "[mm]" : "[deg]")
         << "'\nplot ";
      bool first = true;
      for (const ClosedLoopRun& r : runs) {
        if (std::string(control::toString(r.config.scheme)) != scheme || r.trace_path.empty()) continue;
        gp << (first ? "" : ", ") << "'traces/" << r.label << ".csv' every 5 using 1:"
           << (tr ? kTranslationNorm : kRotationNorm) << " with lines title '" << r.config.patient_speed * 1e3
           << " mm/s'";
        first = false;
      }
      gp << "\n";
    }
    gp << "unset multiplot\n";
  }
  // As the published comparison: per axis, the patient's and the robot's
  // trajectories (scheme c), and the error of each scheme, at the fastest speed.
  const double fastest = runs.back().config.patient_speed;
  auto label = [&](const char* scheme) {
    for (const ClosedLoopRun& r : runs) {
      if (std::string(control::toString(r.config.scheme)) == scheme && r.config.patient_speed == fastest &&
          !r.trace_path.empty()) {
        return "traces/" + r.label + ".csv";
      }
    }
    return std::string();
  };
  if (!label("c").empty()) {
    gp << "set output 'alignment_trajectories.png'\nset multiplot layout 3,2 title 'Alignment at "
       << fastest * 1e3 << " mm/s: patient and robot (scheme c), and the true error of each scheme'\n";
    const char* axes[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      gp << "set title '" << axes[i] << ": tooth (patient) and file (robot), displacement in {G}'\nset xlabel 't [s]'\n"
         << "set ylabel '[mm]'\nplot '" << label("c") << "' every 5 using 1:" << firmware::kTraceToothDisplacementColumn + i
         << " with lines lw 2 title 'patient', '' every 5 using 1:" << firmware::kTraceFileDisplacementColumn + i
         << " with lines title 'robot (c)'\n";
      gp << "set title 'e_" << axes[i] << ": true error in {F}'\nset ylabel '[mm]'\nplot ";
      bool first = true;
      for (const char* scheme : {"a", "b", "c"}) {
        if (label(scheme).empty()) continue;
        gp << (first ? "" : ", ") << "'" << label(scheme) << "' every 5 using 1:" << 6 + i << " with lines title '"
           << scheme << "'";
        first = false;
      }
      gp << "\n";
    }
    gp << "unset multiplot\n";
  }
  gnuplot(o, "alignment.gp", gp.str());
}

void params(const Options& o) {
  ParamsOptions p;
  p.file_section = o.file_section;
  p.side_friction_in_chain = o.variant.side_friction_in_chain;
  p.seed = o.seed;
  p.sensors = o.sensors;
  p.trace_dir = o.out + "/traces";
  std::cout << "params: the 1-D ramp, three sweeps\n";
  const std::vector<ParamsRun> runs = runParams(p, printer());
  std::ostringstream csv, md;
  writeParamsCsv(csv, runs);
  writeFile(o, "params.csv", csv.str());
  md << "# Control parameter selection (SPEC 11.1), simulated\n\n`" << commandLine(o, "params") << "`\n\n"
     << "The 1-D platform ramps at " << p.ramp_speed * 1e3 << " mm/s for " << p.ramp_duration
     << " s from t = 1 s along x of {F}; the file sits in the straight hole L1 and the robot follows through "
     << "the admittance controller with the flexibility compensator (scheme b, no PTM). Distance: RMS over the "
     << p.duration << " s run of the true translation between the file and its start pose on the platform. "
     << "Depth 0 runs with the tip " << p.touch_depth * 1e3 << " mm in the hole.\n\n";
  writeParamsMarkdown(md, runs);
  writeFile(o, "params.md", md.str());
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1200,700\nset datafile separator ','\nset key top left\nset grid\n"
     << "set xlabel 't [s]'\nset ylabel 'distance robot-platform [mm]'\n";
  auto plot = [&](const std::string& sweep, const std::string& title, auto&& label) {
    gp << "set output 'params_" << sweep << ".png'\nset title '" << title << "'\nplot ";
    bool first = true;
    for (const ParamsRun& r : runs) {
      if (r.sweep != sweep || r.run.trace_path.empty()) continue;
      gp << (first ? "" : ", ") << "'traces/" << r.run.label << ".csv' every 2 using 1:" << kTranslationNorm
         << " with lines title '" << label(r) << "'";
      first = false;
    }
    gp << "\n";
  };
  plot("ka", "k_a sweep, k_f = 1 N/mm, 12 mm deep", [](const ParamsRun& r) { return "k_a " + std::to_string(r.k_a).substr(0, 4); });
  plot("kf", "k_f sweep, k_a = 0.8, depth 0",
       [](const ParamsRun& r) { return "k_f " + std::to_string(r.k_f_N_mm).substr(0, 3) + " N/mm"; });
  plot("depth", "insertion depth, k_f = 0 and published", [](const ParamsRun& r) {
    return std::to_string(static_cast<int>(r.depth_mm)) + " mm, k_f " + std::to_string(r.k_f_N_mm).substr(0, 3);
  });
  gnuplot(o, "params.gp", gp.str());
}

void ptmAccuracy(const Options& o) {
  PtmAccuracyOptions p;
  p.seed = o.seed;
  p.sensors = o.sensors;
  p.trace_dir = o.out + "/traces";
  std::cout << "ptm-accuracy: strokes, helix and sinusoids\n";
  const std::vector<PtmAccuracyRow> rows = runPtmAccuracy(p, printer());
  std::ostringstream csv, md;
  writePtmAccuracyCsv(csv, rows);
  writeFile(o, "ptm_accuracy.csv", csv.str());
  md << "# PTM accuracy (SPEC 11.2), simulated\n\n`" << commandLine(o, "ptm-accuracy") << "`\n\n"
     << "The anchor moves on known motions around the nominal pose; string lengths go through the simulated pots "
     << "and ADC (" << (o.sensors == firmware::SensorRealism::kIdeal ? "ideal" : "0.2 mm resolution, +-0.05 mm noise, 12 bits")
     << "), the pot driver and the warm-started PTM solver at " << p.rate_hz
     << " Hz. Errors against the true pose (the lab's reference, the arm's encoders, adds the arm's own "
     << "accuracy); translation per axis of {B}. Orientation two ways: the geodesic angle, |rotation vector of "
     << "R_est R_true^T|; and the quaternion distance SPEC 11.2 names, arccos |q_est . q_true| (Huynh's Phi_3, "
     << "J Math Imaging Vis 35, 2009), which is half the geodesic angle. Some authors call 2 arccos |q_est . q_true|, "
     << "the geodesic angle itself, the quaternion distance: read the published figures with that in mind.\n\n";
  writePtmAccuracyMarkdown(md, rows);
  writeFile(o, "ptm_accuracy.md", md.str());
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1600,800\nset datafile separator ','\nset grid\nset key top left\n"
     << "set output 'ptm_accuracy.png'\nset multiplot layout 2,4 title 'PTM estimate error against the true pose'\n";
  for (const PtmAccuracyRow& r : rows) {
    if (r.trace_path.empty()) continue;
    gp << "set title '" << r.motion << "'\nset xlabel 't [s]'\nset ylabel 'mm, deg'\nplot 'traces/ptm_" << r.motion
       << ".csv' every 5 using 1:8 with lines title 'position [mm]', '' every 5 using 1:9 with lines title "
          "'orientation [deg]'\n";
  }
  gp << "unset multiplot\n";
  gnuplot(o, "ptm_accuracy.gp", gp.str());
}

void preclinical(const Options& o) {
  PreclinicalOptions p;
  p.file_section = o.file_section;
  p.seed = o.seed;
  p.sensors = o.sensors;
  if (o.kf_N_mm >= 0) p.k_f = o.kf_N_mm * 1e3;
  if (o.reverse_prediction_s >= 0) p.torque_prediction_horizon = o.reverse_prediction_s;
  p.patient_speed_tolerance = o.speed_tolerance;
  p.file_fracture_check = o.fracture_check;
  p.fracture_loaded_torque = o.fracture_loaded_torque;
  p.freeze_yield = o.freeze_yield;
  p.variant = o.variant;
  p.trace_dir = o.out + "/traces";
  std::cout << "preclinical: ten canal models, the full procedure each\n";
  const std::vector<PreclinicalRow> rows = runPreclinical(p, printer());
  std::ostringstream csv, md;
  writePreclinicalCsv(csv, rows);
  writeFile(o, "preclinical.csv", csv.str());
  md << "# Pre-clinical evaluation (SPEC 11.4), simulated\n\n`" << commandLine(o, "preclinical") << "`\n\n"
     << "The full procedure (SPEC 8) on each canal model, the patient on the alignment circle at " << p.speed * 1e3
     << " mm/s, k_f = " << p.k_f * 1e-3 << " N/mm, the file's tip " << -p.start_depth * 1e3
     << " mm above the entrance at the start; a simulated dentist presses start, signals the apex when the true tip "
        "is within 0.5 mm of the canal length (SX, which shapes the coronal part: two thirds of the canal length), and "
        "ends the treatment after the last file. Files in the published order (A: SX, S1, S2; B: SX, S1, S2, F1, F2, "
        "F3). Between files the dentist waits 0.5 s in Idle, changes the file and presses start 2 s later; the "
        "canal is not irrigated in these runs (no flush). In HRC Wait the dentist draws the file back 0.5 mm and "
        "presses resume after 1 s, three times in a round at most; after that the treatment is ended there. "
        "Success: no fracture, no ledge, no FREEZE and every file to its working length; fracture and ledge are "
        "the plant's truth. Volumes before and after from the plant's canal as shaped (frusta along the path's arc "
        "length); the instrumented length is the deepest true tip along the path; the apical force is the true "
        "push on the file at every 1 ms plant step. Alignment: where the true file "
        "axis crosses the plane normal to the canal's path at its entrance, from the path's entrance point (S3 "
        "across the path, 2 mm), and the axis's tilt from the path's entrance tangent, over every tick.\n\n";
  writePreclinicalMarkdown(md, rows);
  writeFile(o, "preclinical.md", md.str());
  // Force, torque and state over time for A1 (trace columns: 34 f_z, 37 tau_z, 38 state).
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1400,900\nset datafile separator ','\nset grid\nset key top left\n"
     << "set output 'preclinical_A1.png'\nset multiplot layout 3,1 title 'A1: the procedure over time'\n"
     << "set ylabel 'f_z [N]'\nplot 'traces/preclinical_A1.csv' every 5 using 1:34 with lines title 'measured f_z on the file (- : pressing)'\n"
     << "set ylabel 'tau_z [mN m]'\nplot 'traces/preclinical_A1.csv' every 5 using 1:37 with lines title 'measured tau_z'\n"
     << "set ylabel 'state'\nset xlabel 't [s]'\nset ytics ('idle' 0, 'insertion' 1, 'shaping' 2, 'reverse' 3, 'disengage' 4, "
        "'hrc-wait' 5, 'frozen' 6)\nplot 'traces/preclinical_A1.csv' every 5 using 1:(strcol(38) eq 'idle' ? 0 : "
        "strcol(38) eq 'insertion' ? 1 : strcol(38) eq 'cleaning-shaping' ? 2 : strcol(38) eq 'reverse' ? 3 : "
        "strcol(38) eq 'disengage' ? 4 : strcol(38) eq 'hrc-wait' ? 5 : 6) with steps title 'state'\n"
     << "unset multiplot\n";
  gnuplot(o, "preclinical.gp", gp.str());
}

void faults(const Options& o) {
  FaultCampaignOptions f;
  f.count = o.count;
  f.seed = o.seed;
  f.sensors = o.sensors;
  if (o.reverse_prediction_s >= 0) f.torque_prediction_horizon = o.reverse_prediction_s;
  f.file_fracture_check = o.fracture_check;
  f.fracture_loaded_torque = o.fracture_loaded_torque;
  f.ptm_consistency_check = o.ptm_consistency;
  f.freeze_yield = o.freeze_yield;
  f.variant = o.variant;
  f.run_after = o.after;
  f.only = o.only;
  if (o.only >= 0) {
    f.trace_dir = o.out + "/traces";
    std::cout << "faults: fault " << o.only << " of " << f.count << ", its trace in " << f.trace_dir << "/fault_" << o.only
              << ".csv\n";
  } else {
    std::cout << "faults: " << f.count << " injections\n";
  }
  const std::vector<FaultRow> rows = runFaultCampaign(f, printer());
  std::ostringstream csv, md;
  writeFaultCsv(csv, rows);
  writeFile(o, "faults.csv", csv.str());
  md << "# Fault campaign, simulated\n\n`" << commandLine(o, "faults") << " --count " << f.count
     << (o.only >= 0 ? " --only " + std::to_string(o.only) : std::string()) << "`\n\n"
     << "Each fault in its own run of scheme (c), k_f = 0, injected at a seeded time between 2 and 6 s, the run "
        "going on "
     << o.after << " s after it; scenarios in turn: the file in free air on the alignment circle at 2.5 mm/s, "
        "6 mm deep in B3 on the circle, 4 mm deep in A1 with a static patient. Detected: the supervisor's verdict "
        "left OK at or after the injection (FREEZE or HRC). The patient-speed check (S3) is on in "
        "every run, as by default. The canal obstruction runs the procedure instead (the F1 file started 7 mm deep in A1, the patient "
        "still, injected between 1 and 4 s while the file cuts; a torque ramp of 0.05, 0.10, 0.12, 0.15, 0.20, "
        "0.23, 0.30 or 0.40 mN·m per ms by channel once the file next turns forward, up to 30 mN·m): there the state machine's Reverse counts as the safe "
        "reaction too, and the ticks count from the obstruction's onset (a slow ramp takes its time to reach "
        "8 mN·m). The file fracture runs the same procedure: the file breaks the next time it cuts forward under "
        "more than 0.5, 1, 1.5, 2, 2.5 or 3 mN·m by channel (docs/fracture.md), the ticks counted from the break. "
        "Took effect: the obstruction met or the file broken within the run; missed counts only those. The "
        "supervisor's fracture check is "
     << (o.fracture_check ? "on (the default; --fracture-check off turns it off)" : "off")
     << "; its PTM-consistency check (docs/pose-estimator.md) is "
     << (o.ptm_consistency ? "on (the default; --ptm-consistency off turns it off)" : "off")
     << "; after a FREEZE the arm "
     << (o.freeze_yield ? "yields to a load growing on the file (the default, docs/freeze-yield.md; --freeze-yield off holds it)"
                        : "holds against any load (--freeze-yield off)")
     << (o.variant.apical_hold ? "; without a feed force the z admittance takes the file no deeper than the feed had (the default, "
                         "docs/control-gains.md; --apical-hold off: the published filter)"
                       : "; the z admittance is the published filter (--apical-hold off)")
     << ". S2 exceeded: the plant's true apical force above 3.9 N or axial torque above 12 mN·m at any plant "
        "step (1 ms) of the run.\n\n";
  writeFaultSummaryMarkdown(md, rows);
  Options rerun = o;
  rerun.out = "DIR";
  rerun.only = -1;
  writeFaultRerunsMarkdown(md, rows, commandLine(rerun, "faults") + " --count " + std::to_string(f.count));
  writeFile(o, "faults.md", md.str());
}

void obstruction(const Options& o) {
  ObstructionOptions b;
  b.seed = o.seed;
  b.sensors = o.sensors;
  b.variant = o.variant;
  const std::vector<ObstructionRow> rows = runObstructionStudy(b, printer());
  std::ostringstream csv, md;
  writeObstructionCsv(csv, rows);
  writeFile(o, "obstruction.csv", csv.str());
  md << "# Canal obstruction: the reaction chain by ramp, simulated\n\n`" << commandLine(o, "obstruction") << "`\n\n"
     << "The procedure on A1 (the F1 file started 7 mm deep, the patient still); at a seeded time between 1 and 4 s an "
        "obstruction is armed: the next time the file turns forward it grips it with a torque rising at the ramp, up to "
        "30 mN·m, until the file stops or turns back. Times from its onset, in the plant's truth; the reaction is the "
        "controller's first safe answer (the state machine's Reverse or an override, or the supervisor leaving OK); the "
        "peak torque over every plant step (1 ms). "
     << b.runs_per_rate << " runs per ramp, seeds " << b.seed << " on.\n\n";
  writeObstructionMarkdown(md, rows);
  writeFile(o, "obstruction.md", md.str());
}

void estimator(const Options& o) {
  EstimatorOptions e;
  e.first_seed = o.seed;
  e.sensors = o.sensors;
  e.duration = o.duration;
  e.measurement = o.variant.string_cells ? control::StringMeasurement::kStringCells : control::StringMeasurement::kPtmPose;
  std::cout << "estimator: the patient-pose estimator against the truth, seeds " << e.first_seed << " to "
            << e.first_seed + static_cast<std::uint32_t>(e.seeds) - 1 << "\n";
  const std::vector<EstimatorRow> rows = runEstimator(e, printer());
  std::ostringstream csv, md;
  writeEstimatorCsv(csv, rows);
  writeFile(o, "estimator.csv", csv.str());
  md << "# The patient-pose estimator against the truth, simulated\n\n`" << commandLine(o, "estimator") << "`\n\n"
     << "The alignment scenario (SPEC 11.3) with scheme (c), k_f = 0, the file 6 mm deep in A1, "
     << (o.sensors == firmware::SensorRealism::kIdeal ? "ideal" : "realistic") << " sensors, " << e.duration
     << " s per run. Each estimate of the tooth's pose in the world is seen from the file at the arm's pose as "
        "the controller computes it (calibrated TCP and kinematics) and compared with the plant's true tooth in "
        "{F}, from 2 s on (the start-up excluded): the Kalman estimator (control/patient_pose_estimator.h, "
     << (e.measurement == control::StringMeasurement::kStringCells ? "reading each string as its pot's cell"
                                                                   : "reading the PTM's solved pose")
     << "), the alpha-beta tracker the loop uses (control/patient_pose_filter.h, theta 0.9) and the raw PTM pose. "
        "Errors are norms (translation; rotation angle). Speeds: the tooth's in the world, true by differences of "
        "the plant's pose over a tick, the Kalman estimate's velocity norm, and the speeds S3 judges (that norm less 5 of its "
        "sigmas, ControllerApp::patientSpeed); their peaks over the run. Rows: the worst of the seeds in "
        "each column (ratios: lowest–highest).\n\n";
  writeEstimatorMarkdown(md, rows);
  writeFile(o, "estimator.md", md.str());
}

void soak(const Options& o) {
  SoakOptions k;
  k.hours = o.hours;
  k.seed = o.seed;
  k.threads = o.threads;
  k.sensors = o.sensors;
  k.file_fracture_check = o.fracture_check;
  k.fracture_loaded_torque = o.fracture_loaded_torque;
  k.variant = o.variant;
  if (o.reverse_prediction_s >= 0) k.torque_prediction_horizon = o.reverse_prediction_s;
#ifdef DENTIBOT_HEAP_COUNTER
  k.thread_heap_allocations = &dentibot::tools::threadHeapAllocations;
#endif
  std::cout << "soak: " << o.hours << " h of one controller and " << o.hours << " h of treatments, " << k.threads
            << " at a time\n";
  const SoakResult soak = runSoak(k, printer());
  std::ostringstream hours, procs, md;
  writeSoakHoursCsv(hours, soak);
  writeFile(o, "soak_hours.csv", hours.str());
  writeSoakProceduresCsv(procs, soak);
  writeFile(o, "soak_procedures.csv", procs.str());
  md << "# Soak, simulated\n\n`" << commandLine(o, "soak") << "`\n\n"
     << "Two parts of " << o.hours << " simulated hours each (docs/soak.md says what each checks and why). "
        "**Continuous**: one controller under its executive, never restarted, scheme (c) tracking the jaw in random "
        "motion (bounded by 2.5 mm/s and 1 deg/s) with the file in free air. **Procedures**: randomized treatments "
        "back to back, each its own controller as on the robot (the canal model is its configuration): a model of "
        "A1–B5 with its published files, the patient on the alignment circle or in random motion at 1.5–2.5 mm/s, "
        "its own seed, the simulated dentist of the pre-clinical evaluation. Task CPU time: "
        "CLOCK_THREAD_CPUTIME_ID around each task on this host, against the task's budget in the executive's table; "
        "heap allocations: operator new calls from the first tick to the last (tools/common/heap_counter.h); "
        "the executive's own counts run on the simulated clock. Wall time "
     << std::lround(soak.wall_seconds) << " s with " << k.threads << " threads.\n\n";
  writeSoakMarkdown(md, soak);
  writeFile(o, "soak.md", md.str());
  // soak_hours.csv: 1 hour, 3 RMS error [mm], 4 max [mm], 5 RMS [deg], 12 sample, 13 estimate, 17 control CPU [us].
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,700\nset datafile separator ','\nset key autotitle columnhead\n"
     << "set output 'soak.png'\nset multiplot layout 2,1 title 'The continuous run hour by hour'\nset xlabel 'hour'\n"
     << "set ylabel 'error [mm], [deg]'\nplot 'soak_hours.csv' using 1:3 with linespoints title 'RMS error [mm]', "
        "'' using 1:5 with linespoints title 'RMS error [deg]', '' using 1:4 with linespoints title 'max error [mm]'\n"
     << "set ylabel 'CPU [us]'\nplot 'soak_hours.csv' using 1:13 with linespoints title 'estimate (largest)', "
        "'' using 1:12 with linespoints title 'sample (largest)', '' using 1:17 with linespoints title 'control (largest)'\n"
     << "unset multiplot\n";
  gnuplot(o, "soak.gp", gp.str());
}

void calibration(const Options& o) {
  CalibrationSurveyOptions c;
  c.first_seed = o.seed;
  std::cout << "calibration: the rig's calibrations, seeds " << c.first_seed << " to " << c.first_seed + c.seeds - 1 << "\n";
  const std::vector<CalibrationRow> rows = runCalibrationSurvey(c, printer());
  std::ostringstream csv, md;
  writeCalibrationCsv(csv, rows);
  writeFile(o, "calibration.csv", csv.str());
  md << "# The simulated rig's calibrations\n\n`" << commandLine(o, "calibration") << "`\n\n"
     << "Each seed builds the rig within its tolerances and calibrates it as the real one is (docs/calibration.md): "
        "TCP by the four-pose pivot with two files, the pots on a jig, the preoperative image registered to the brace "
        "by its six anchor balls, the gravity identification. Errors of each result against the plant's truth; the "
        "residuals are what the bench sees of them. Then the alignment circle in free air (scheme c, "
     << c.duration << " s at 2.5 mm/s): the true tooth pose in the file frame against its start, on the rig built "
        "exactly to its drawings (`--rig design`) and on the toleranced, calibrated rig (the default).\n\n";
  writeCalibrationMarkdown(md, rows);
  writeFile(o, "calibration.md", md.str());
}

void fileStiffnessStudy(const Options& o) {
  std::cout << "file-stiffness: six files, insertion depths 0-12 mm\n";
  const std::vector<FileStiffnessRow> rows = fileStiffness();
  std::ostringstream csv, md;
  writeFileStiffnessCsv(csv, rows);
  writeFile(o, "file_stiffness.csv", csv.str());
  md << "# The file's lateral stiffness at the canal entrance\n\n`" << commandLine(o, "file-stiffness") << "`\n\n"
     << "The plant's file as a cantilever clamped in the chuck 5 mm above {F}, E = 80 GPa, its section circular; "
        "a contact at the canal entrance with the tip the given depth inside: k = 1 / G_ee [N/m] (sim/file_contact.h), "
        "and in brackets the outer loop's gain per sample k_a k T / b_a at the published x gains (k_a 0.8, b_a 40, "
        "T 50 ms). SPEC 6's uniform 0.6 mm section is the same for every file; tapered: each file's own diameter "
        "(sim/file_size.h) at each point, the top of the working part above {F}.\n\n";
  writeFileStiffnessMarkdown(md, rows);
  const double g_c = control::criticalLoopGain(control::LateralForceLoop::published());
  md << "\nThe lateral force loop linearised with the published gains, the arm's 15 ms lag and one tick of "
        "transport (control/lateral_force_loop.h) loses stability at a loop gain per sample of "
     << std::fixed << std::setprecision(3) << g_c << "; the procedure holds its scheduled gain at most "
     << firmware::ControllerConfig{}.max_lateral_loop_gain << " (controller_app.h), half of it.\n";
  writeFile(o, "file_stiffness.md", md.str());
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"dentibot-experiments: the evaluation protocols of SPEC 11 in simulation (CSV, Markdown, PNG)",
               "dentibot-experiments"};
  app.add_option("COMMAND", o.cmd,
                 "alignment | params | ptm-accuracy | preclinical | calibration | estimator | file-stiffness | faults | "
                 "obstruction | soak | all")
      ->required()
      ->check(CLI::IsMember({"alignment", "params", "ptm-accuracy", "preclinical", "calibration", "estimator",
                             "file-stiffness", "faults", "obstruction", "soak", "all"}));
  app.add_option("--out", o.out, "output folder (created)")->required();
  dentibot::cli::addSeed(app, o.seed);
  bool ideal = false;
  dentibot::cli::addSensors(app, ideal);
  dentibot::cli::addDuration(app, o.duration, 3600.0)->description("alignment, estimator: simulated seconds per run");
  std::string canal;
  app.add_option("--canal", canal, "alignment: the canal (default A1, the acrylic model)");
  double depth_m = 6e-3;
  dentibot::cli::addInsertionDepth(app, depth_m)->description("alignment: insertion depth of the file, mm (default 6)");
  dentibot::cli::addFlexibilityGain(app, o.kf_N_mm)
      ->description("alignment: flexibility gain, N/mm (default 0.8, as published); preclinical: default 0");
  dentibot::cli::addPoseFilter(app, o.pose_filter);
  dentibot::cli::addSideFriction(app, o.variant.side_friction_in_chain)
      ->description("alignment, params, preclinical, faults, obstruction, soak: the plant's wall friction on the bent file's lateral contacts: chain "
                    "(through the feed chain's compliance, the default) | rigid (docs/file-model.md)");
  dentibot::cli::addLoopPose(app, o.variant.loop_on_estimator)
      ->description("alignment, preclinical, faults, obstruction, soak: the tooth pose the position loop follows: estimator (the Kalman "
                    "patient-pose estimator) | tracker (the alpha-beta filter, the default; docs/pose-estimator.md)");
  dentibot::cli::addStringMeasurement(app, o.variant.string_cells)
      ->description("alignment, estimator, preclinical, faults, obstruction, soak: how the patient-pose estimator "
                    "reads the strings: cells (each string's quantiser cell, the default) | pose (the PTM's solved "
                    "pose; docs/pose-estimator.md)");
  dentibot::cli::addReversePrediction(app, o.reverse_prediction_s)
      ->description("preclinical, faults, soak: the state machine's predictive Reverse with this horizon, ms (default 35; "
                    "0: off, the threshold alone; docs/obstruction.md)");
  dentibot::cli::addSpeedTolerance(app, o.speed_tolerance)
      ->description("preclinical: S3's tolerance over its limits (default 0.10; docs/pose-estimator.md)");
  dentibot::cli::addSpeedSigmas(app, o.variant.speed_sigmas)
      ->description("alignment, preclinical, faults, obstruction, soak: S3 judges the pose estimator's speeds less "
                    "this many of their standard deviations (default 5; docs/pose-estimator.md)");
  app.add_option("--after", o.after, "faults: seconds each run goes on after its injection")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();
  app.add_option("--count", o.count, "faults: how many")->check(dentibot::cli::Integer(1, 1000000))->capture_default_str();
  app.add_option("--only", o.only,
                 "faults: run only the fault of this index (faults.csv's first column; the same run as in the whole "
                 "campaign of --count and --seed), its per-tick trace in DIR/traces/fault_K.csv")
      ->check(dentibot::cli::Integer(0, 999999));
  app.add_option("--hours", o.hours, "soak: simulated hours of each part")
      ->check(CLI::Range(0.01, 240.0))
      ->capture_default_str();
  app.add_option("--threads", o.threads, "soak: runs at a time")->check(dentibot::cli::Integer(1, 64))->capture_default_str();
  dentibot::cli::addOnOff(app, "--fracture-check", o.fracture_check,
                          "preclinical, faults, soak: the supervisor's file-fracture FREEZE (on by default: docs/fracture.md)");
  dentibot::cli::addFractureLoadedTorque(app, o.fracture_loaded_torque)
      ->description("preclinical, faults, soak: the torque from which the fracture check takes the cutting file as "
                    "loaded, mN*m (default 1.5; docs/fracture.md)");
  dentibot::cli::addOnOff(app, "--ptm-consistency", o.ptm_consistency,
                          "faults: the supervisor's FREEZE on the PTM's inconsistency with the jaw's motion (on by default: docs/pose-estimator.md)");
  dentibot::cli::addOnOff(app, "--freeze-yield", o.freeze_yield,
                          "preclinical, faults: after a FREEZE the arm yields to a load growing on the file (on by "
                          "default: docs/freeze-yield.md)");
  dentibot::cli::addOnOff(app, "--apical-hold", o.variant.apical_hold,
                          "alignment, preclinical, faults, obstruction, soak: scheme c without a feed force takes the file no deeper than "
                          "the feed had (on by default: docs/control-gains.md; off: the published z admittance)");
  dentibot::cli::addOnOff(app, "--tooth-feedforward", o.variant.tooth_feedforward,
                          "alignment, preclinical, faults, obstruction, soak: scheme c adds the tooth's estimated velocity to the position "
                          "loop's twist (off by default, the published PD alone: docs/control-gains.md says why)");
  dentibot::cli::addOnOff(app, "--stop-feed-at-file", o.variant.stop_feed_at_file,
                          "alignment, preclinical, faults, obstruction, soak: scheme c stops a feed where the file is, not where the "
                          "command had run ahead of it (on by default: docs/control-gains.md)");
  std::string file_section = "spec";
  app.add_option("--file-section", file_section,
                 "params, preclinical: the plant's file in bending: spec (SPEC 6's uniform 0.6 mm, the default) | "
                 "tapered (each file's own diameter; docs/file-model.md)")
      ->check(CLI::IsMember({"spec", "tapered"}))
      ->capture_default_str();
  bool no_plots = false;
  app.add_flag("--no-plots", no_plots, "skip gnuplot");
  app.footer(kCommands);
  return dentibot::cli::runProgram(app, argc, argv, [&]() -> int {
    o.sensors = ideal ? firmware::SensorRealism::kIdeal : firmware::SensorRealism::kRealistic;
    o.plots = !no_plots;
    o.file_section = file_section == "tapered" ? firmware::FileSection::kTapered : firmware::FileSection::kSpecUniform;
    o.depth_mm = depth_m * 1e3;
    if (o.only >= 0 && o.cmd != "faults") fail("--only: a fault of the campaign; only the faults command takes it");
    if (o.only >= o.count) {
      fail("--only " + std::to_string(o.only) + ": the campaign of --count " + std::to_string(o.count) +
           " has the faults 0 to " + std::to_string(o.count - 1));
    }
    if ((o.cmd == "alignment" || o.cmd == "all") && !(o.depth_mm > 0)) fail("--depth: the alignment runs need the file in the canal (> 0 mm)");
    if (!canal.empty() && (o.canal = sim::findCanalModel(canal.c_str())) == nullptr) {
      fail("--canal: unknown canal model \"" + canal + "\"");
    }
    std::string why;
    if (!dentibot::tools::makeDirectories(o.out + "/traces", why)) failOutput(why);
    try {
      if (o.cmd == "alignment" || o.cmd == "all") alignment(o);
      if (o.cmd == "params" || o.cmd == "all") params(o);
      if (o.cmd == "ptm-accuracy" || o.cmd == "all") ptmAccuracy(o);
      if (o.cmd == "preclinical" || o.cmd == "all") preclinical(o);
      if (o.cmd == "calibration" || o.cmd == "all") calibration(o);
      if (o.cmd == "estimator") estimator(o);
      if (o.cmd == "file-stiffness") fileStiffnessStudy(o);
      if (o.cmd == "faults") faults(o);
      if (o.cmd == "obstruction") obstruction(o);
      if (o.cmd == "soak") soak(o);
    } catch (const std::runtime_error& e) {
      failOutput(e.what());
    }
    std::cout << "wrote " << o.out << "\n";
    return 0;
  });
}
