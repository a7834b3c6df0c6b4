// dentibot: the controller program.
//   dentibot [sim] [options]   the controller against the simulated plant
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "dentibot/control/spatial.h"
#include "dentibot/firmware/sim_run.h"
#include "dentibot/sim/canal_model.h"

namespace {

using namespace dentibot;

const char* kUsage =
    "usage: dentibot [sim] [options]\n"
    "\n"
    "sim (default): the controller under its cyclic executive against the\n"
    "simulated plant (arm, patient, string pots through their ADC, the ATI\n"
    "board on a simulated CAN link, the file in free air or in a canal), the\n"
    "simulator owning time.\n"
    "  --scenario NAME   alignment (default: the slanted circle of SPEC 11.3) | static |\n"
    "                    ramp (the 1-D platform of SPEC 11.1: --speed along x of the file\n"
    "                    frame for 10 s from t = 1 s) | random (bounded by --speed, 1 deg/s)\n"
    "  --scheme a|b|c    control scheme (default c; a and b react to contact only)\n"
    "  --procedure       run the procedure of SPEC 8 (state machine, handpiece, a simulated\n"
    "                    dentist who starts, signals the apex and ends the round) instead of\n"
    "                    the fixed scheme; use with --canal and --file\n"
    "  --speed MM_S      mean patient speed (default 2.5)\n"
    "  --duration S      simulated seconds (default 60)\n"
    "  --seed N          seed of the plant's errors and noise (default 1)\n"
    "  --inner-hz HZ     inner-loop rate, 100 or 1000 (default 100)\n"
    "  --sensors MODE    realistic (default) | ideal (no quantisation, noise or arm errors)\n"
    "  --canal MODEL     none (default: file in free air) | A1..A5 | B1..B5 | L1 (straight hole of\n"
    "                    the 1-D platform): the file sits in that canal\n"
    "  --canal-file PATH the first canal model in PATH (format: docs/canal-models.md)\n"
    "  --depth MM        insertion depth of the file tip in the canal at the start (default 6;\n"
    "                    negative: above the entrance)\n"
    "  --kf N_PER_MM     flexibility compensator gain k_f on x and y (default 0.8, as published)\n"
    "  --ka K            admittance gain k_a on x and y (default 0.8, as published)\n"
    "  --file SIZE[,...] SX | S1 | S2 | F1 | F2 | F3 (default: a generic 0.3 -> 1.2 mm file); with\n"
    "                    --procedure a sequence (S1,S2,F1) is used in turn, one round per file\n"
    "  --spin RPM        constant handpiece speed, + cutting direction (default 0: not rotating)\n"
    "  --lateral-schedule on|off  procedure: lateral admittance gain lowered with the depth (default\n"
    "                    on; off: the published gain at every depth)\n"
    "  --wall MATERIAL   resin (default: the acrylic and resin training blocks of SPEC 11.4) | dentin\n"
    "  --pose-filter T   smoothing theta of the patient-pose filter, in [0, 1) (default 0.9;\n"
    "                    off: the raw PTM pose drives the loop, as published)\n"
    "  --deadband on|off admittance input dead-band (default on; off: the published filter alone)\n"
    "  --out DIR         write DIR/trace.csv (per tick), DIR/summary.csv and DIR/summary.md\n"
    "  --speed-check on|off  the supervisor's S3 patient-speed freeze (default off: the SPEC 11\n"
    "                    runs' 2.5 mm/s mean speed peaks above the limit by design)\n"
    "Exit status: 0 when the run ends without a FREEZE, 1 after a FREEZE, 2 on bad usage.\n";

int usageError(const char* msg, const char* arg) {
  std::fprintf(stderr, "dentibot: %s%s\n\n%s", msg, arg, kUsage);
  return 2;
}

bool parseDouble(const char* s, double* out) {
  char* end = nullptr;
  *out = std::strtod(s, &end);
  return end != s && *end == '\0';
}

bool makeDirs(const char* path) {
  char buf[1024];
  const std::size_t n = std::strlen(path);
  if (n == 0 || n >= sizeof buf) return false;
  std::memcpy(buf, path, n + 1);
  for (std::size_t i = 1; i <= n; ++i) {
    if (buf[i] == '/' || buf[i] == '\0') {
      const char c = buf[i];
      buf[i] = '\0';
      if (mkdir(buf, 0755) != 0 && errno != EEXIST) return false;
      buf[i] = c;
    }
  }
  return true;
}

void writeSummary(std::FILE* csv, std::FILE* md, const firmware::SimRunConfig& c, const firmware::SimRunResult& r) {
  const double sim_s = static_cast<double>(r.ticks) / c.inner_rate_hz;
  if (csv != nullptr) {
    std::fprintf(csv,
                 "scenario,scheme,speed_mm_s,duration_s,inner_hz,sensors,seed,ticks,rms_error_mm,max_error_mm,"
                 "rms_rotation_deg,max_rotation_deg,lag_estimate_mm,ptm_failures,verdict,freeze_reason,freeze_time_s,"
                 "tick_overruns,slips,task_overruns,telemetry_dropped,wall_s,realtime_factor\n");
    std::uint32_t task_overruns = 0;
    for (const auto& t : r.executive.tasks) task_overruns += t.overruns;
    std::fprintf(csv, "%s,%s,%.2f,%.1f,%.0f,%s,%u,%llu,%.4f,%.4f,%.4f,%.4f,%.4f,%u,%s,%s,%.3f,%u,%u,%u,%llu,%.3f,%.1f\n",
                 firmware::toString(c.scenario), control::toString(c.scheme), c.patient_speed * 1e3, c.duration,
                 c.inner_rate_hz, c.sensors == firmware::SensorRealism::kIdeal ? "ideal" : "realistic", c.seed,
                 static_cast<unsigned long long>(r.ticks), r.rms_translation_error * 1e3,
                 r.max_translation_error * 1e3, control::radToDeg(r.rms_rotation_error),
                 control::radToDeg(r.max_rotation_error), r.predicted_lag_error * 1e3, r.ptm_failures,
                 firmware::toString(r.verdict), firmware::toString(r.reason), r.freeze_time,
                 r.executive.tick_overruns, r.executive.slips, task_overruns,
                 static_cast<unsigned long long>(r.telemetry_dropped), r.wall_seconds, sim_s / r.wall_seconds);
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
    std::fprintf(f, "| true tracking error (tooth in file frame vs start) | RMS %.3f mm, max %.3f mm |\n",
                 r.rms_translation_error * 1e3, r.max_translation_error * 1e3);
    std::fprintf(f, "| true rotation error | RMS %.3f deg, max %.3f deg |\n", control::radToDeg(r.rms_rotation_error),
                 control::radToDeg(r.max_rotation_error));
    std::fprintf(f, "| P-loop lag estimate v / k_p | %.3f mm |\n", r.predicted_lag_error * 1e3);
    std::fprintf(f, "| S3 (error <= 2 mm at every tick) | %s |\n", r.max_translation_error <= 2e-3 ? "met" : "NOT met");
    std::fprintf(f, "| canal | %s |\n", c.canal != nullptr ? c.canal->name : "none (free air)");
    std::fprintf(f, "| mean abs contact wrench on the file | %.4f %.4f %.4f N, %.3f %.3f %.3f mN*m |\n",
                 r.mean_abs_wrench[0], r.mean_abs_wrench[1], r.mean_abs_wrench[2], r.mean_abs_wrench[3] * 1e3,
                 r.mean_abs_wrench[4] * 1e3, r.mean_abs_wrench[5] * 1e3);
    std::fprintf(f, "| PTM solves not converged | %u |\n", r.ptm_failures);
    std::fprintf(f, "| verdict at the end | %s (%s) |\n", firmware::toString(r.verdict), firmware::toString(r.reason));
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
    std::fprintf(f, "| max patient speed estimate (supervisor, %.1f s window) | %.3f mm/s, %.3f deg/s |\n", 1.0,
                 r.max_patient_speed_estimate * 1e3, control::radToDeg(r.max_patient_angular_speed_estimate));
    std::fprintf(f, "| executive | %u tick overruns, %u slips |\n", r.executive.tick_overruns, r.executive.slips);
    std::fprintf(f, "| wall clock | %.2f s (%.0f x real time) |\n", r.wall_seconds, sim_s / r.wall_seconds);
  }
}

}  // namespace

int main(int argc, char** argv) {
  firmware::SimRunConfig cfg;
  cfg.progress = stdout;
  const char* out_dir = nullptr;
  int i = 1;
  if (i < argc && std::strcmp(argv[i], "sim") == 0) ++i;
  for (; i < argc; ++i) {
    const char* a = argv[i];
    if (std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (std::strcmp(a, "--procedure") == 0) {
      cfg.procedure = true;
      continue;
    }
    if (i + 1 >= argc) return usageError("missing value for ", a);
    const char* v = argv[++i];
    double x = 0;
    if (std::strcmp(a, "--out") == 0) {
      out_dir = v;
    } else if (std::strcmp(a, "--scenario") == 0) {
      if (std::strcmp(v, "alignment") == 0) {
        cfg.scenario = firmware::Scenario::kAlignmentCircle;
      } else if (std::strcmp(v, "static") == 0) {
        cfg.scenario = firmware::Scenario::kStatic;
      } else if (std::strcmp(v, "ramp") == 0) {
        cfg.scenario = firmware::Scenario::kLinearRamp;
      } else if (std::strcmp(v, "random") == 0) {
        cfg.scenario = firmware::Scenario::kRandom;
      } else {
        return usageError("unknown scenario ", v);
      }
    } else if (std::strcmp(a, "--scheme") == 0) {
      if (std::strcmp(v, "a") == 0) {
        cfg.scheme = control::ControlScheme::kAdmittanceOnly;
      } else if (std::strcmp(v, "b") == 0) {
        cfg.scheme = control::ControlScheme::kAdmittanceFlexibility;
      } else if (std::strcmp(v, "c") == 0) {
        cfg.scheme = control::ControlScheme::kHybrid;
      } else {
        return usageError("scheme must be a, b or c, not ", v);
      }
    } else if (std::strcmp(a, "--speed-check") == 0) {
      if (std::strcmp(v, "on") == 0) {
        cfg.patient_speed_check = true;
      } else if (std::strcmp(v, "off") == 0) {
        cfg.patient_speed_check = false;
      } else {
        return usageError("speed-check must be on or off, not ", v);
      }
    } else if (std::strcmp(a, "--lateral-schedule") == 0) {
      if (std::strcmp(v, "on") == 0) {
        cfg.lateral_gain_schedule = true;
      } else if (std::strcmp(v, "off") == 0) {
        cfg.lateral_gain_schedule = false;
      } else {
        return usageError("lateral-schedule must be on or off, not ", v);
      }
    } else if (std::strcmp(a, "--wall") == 0) {
      if (std::strcmp(v, "resin") == 0) {
        cfg.wall = firmware::WallMaterial::kResinBlock;
      } else if (std::strcmp(v, "dentin") == 0) {
        cfg.wall = firmware::WallMaterial::kDentin;
      } else {
        return usageError("wall must be resin or dentin, not ", v);
      }
    } else if (std::strcmp(a, "--pose-filter") == 0) {
      const double th = std::strcmp(v, "off") == 0 ? 0.0 : std::atof(v);
      if (!(th >= 0.0 && th < 1.0) || (th == 0.0 && std::strcmp(v, "off") != 0 && std::strcmp(v, "0") != 0)) {
        return usageError("pose-filter must be off or a theta in [0, 1), not ", v);
      }
      cfg.pose_filter_theta = th;
    } else if (std::strcmp(a, "--deadband") == 0) {
      if (std::strcmp(v, "on") == 0) {
        cfg.admittance_deadband = true;
      } else if (std::strcmp(v, "off") == 0) {
        cfg.admittance_deadband = false;
      } else {
        return usageError("deadband must be on or off, not ", v);
      }
    } else if (std::strcmp(a, "--canal") == 0) {
      if (std::strcmp(v, "none") == 0) {
        cfg.canal = nullptr;
      } else if ((cfg.canal = sim::findCanalModel(v)) == nullptr) {
        return usageError("unknown canal model ", v);
      }
    } else if (std::strcmp(a, "--canal-file") == 0) {
      // The first model line of a file in the CT pipeline's format (docs/canal-models.md).
      static sim::CanalModel loaded;
      std::FILE* in = std::fopen(v, "r");
      if (in == nullptr) return usageError("cannot read ", v);
      char line[1024];
      bool found = false;
      while (!found && std::fgets(line, sizeof line, in) != nullptr) {
        const char* p = line;
        while (*p == ' ' || *p == '\t') ++p;
        if (*p == '#' || *p == '\n' || *p == '\0') continue;
        if (!sim::parseCanalModel(line, loaded)) {
          std::fclose(in);
          return usageError("malformed canal model line in ", v);
        }
        found = true;
      }
      std::fclose(in);
      if (!found) return usageError("no canal model in ", v);
      cfg.canal = &loaded;
    } else if (std::strcmp(a, "--file") == 0) {
      // One size, or a sequence for the dentist's rounds: S1,S2,F1.
      cfg.dentist.file_count = 0;
      const char* p = v;
      while (*p != '\0') {
        char name[4] = {};
        int n = 0;
        while (p[n] != '\0' && p[n] != ',' && n < 3) {
          name[n] = p[n];
          ++n;
        }
        const sim::FileSize* f = sim::findFileSize(name);
        if (f == nullptr || (p[n] != '\0' && p[n] != ',') ||
            cfg.dentist.file_count >= static_cast<int>(cfg.dentist.files.size())) {
          return usageError("file must be a size or a comma-separated sequence of up to six, not ", v);
        }
        cfg.dentist.files[static_cast<std::size_t>(cfg.dentist.file_count++)] = f;
        p += n;
        if (*p == ',') ++p;
      }
      if (cfg.dentist.file_count == 0) return usageError("no file size in ", v);
      cfg.file_size = cfg.dentist.files[0];
      if (cfg.dentist.file_count == 1) cfg.dentist.file_count = 0;  // one round with the plant's file
    } else if (std::strcmp(a, "--sensors") == 0) {
      if (std::strcmp(v, "ideal") == 0) {
        cfg.sensors = firmware::SensorRealism::kIdeal;
      } else if (std::strcmp(v, "realistic") == 0) {
        cfg.sensors = firmware::SensorRealism::kRealistic;
      } else {
        return usageError("sensors must be ideal or realistic, not ", v);
      }
    } else if (!parseDouble(v, &x)) {
      return usageError("bad number for ", a);
    } else if (std::strcmp(a, "--speed") == 0 && x > 0 && x <= 50) {
      cfg.patient_speed = x * 1e-3;
    } else if (std::strcmp(a, "--kf") == 0 && x >= 0 && x <= 10) {
      cfg.k_f = x * 1e3;
    } else if (std::strcmp(a, "--spin") == 0 && x >= -1000 && x <= 1000) {
      cfg.file_speed_rpm = x;
    } else if (std::strcmp(a, "--ka") == 0 && x >= 0 && x <= 10) {
      cfg.k_a_lateral = x;
    } else if (std::strcmp(a, "--depth") == 0 && x >= -5 && x <= 15) {
      cfg.insertion_depth = x * 1e-3;
    } else if (std::strcmp(a, "--duration") == 0 && x > 0) {
      cfg.duration = x;
    } else if (std::strcmp(a, "--seed") == 0 && x >= 0) {
      cfg.seed = static_cast<std::uint32_t>(x);
    } else if (std::strcmp(a, "--inner-hz") == 0 && (x == 100 || x == 1000)) {
      cfg.inner_rate_hz = x;
    } else {
      return usageError("bad option or value: ", a);
    }
  }
  std::FILE* trace = nullptr;
  std::FILE* csv = nullptr;
  std::FILE* md = nullptr;
  if (out_dir != nullptr) {
    if (!makeDirs(out_dir)) return usageError("cannot create ", out_dir);
    char path[1100];
    std::snprintf(path, sizeof path, "%s/trace.csv", out_dir);
    trace = std::fopen(path, "w");
    std::snprintf(path, sizeof path, "%s/summary.csv", out_dir);
    csv = std::fopen(path, "w");
    std::snprintf(path, sizeof path, "%s/summary.md", out_dir);
    md = std::fopen(path, "w");
    if (trace == nullptr || csv == nullptr || md == nullptr) return usageError("cannot write into ", out_dir);
    cfg.trace_csv = trace;
  }
  std::printf("dentibot sim: %s, scheme %s, patient %.2f mm/s, %.0f s at %.0f Hz, %s sensors, seed %u\n",
              firmware::toString(cfg.scenario), control::toString(cfg.scheme), cfg.patient_speed * 1e3, cfg.duration,
              cfg.inner_rate_hz, cfg.sensors == firmware::SensorRealism::kIdeal ? "ideal" : "realistic", cfg.seed);
  const firmware::SimRunResult r = firmware::runSimulation(cfg);
  std::printf("\n");
  writeSummary(csv, md, cfg, r);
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
    if (r.ledge_time >= 0) std::printf("  %8.2f s  a LEDGE formed (plant)\n", r.ledge_time);
    std::printf("final state %s; %d reverse events; max apical force %.2f N; deepest tip %.2f mm; file %s%s\n",
                fsm::toString(r.final_state), r.reverse_events, r.max_apical_force, r.max_true_depth * 1e3,
                r.file_fractured ? "FRACTURED" : "intact", r.ledge ? ", LEDGE" : "");
  }
  for (std::FILE* f : {trace, csv, md})
    if (f != nullptr) std::fclose(f);
  if (out_dir != nullptr) std::printf("\nwrote %s/trace.csv, summary.csv, summary.md\n", out_dir);
  return r.verdict == firmware::Verdict::kFreeze ? 1 : 0;
}
