// dentibot: the controller program.
//   dentibot [demo] [--speed MM_S] [--duration S] [--seed N] [--inner-hz HZ] [--trace FILE]
// runs the closed-loop demonstration of the control core against the
// simulated plant (no hardware needed).
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "dentibot/control/spatial.h"
#include "dentibot/firmware/tracking_demo.h"

namespace {

const char* kUsage =
    "usage: dentibot [demo] [options]\n"
    "\n"
    "demo (default): the arm tracks a patient moving on the slanted circle of\n"
    "the alignment experiment, through the PTM and the hybrid controller\n"
    "(scheme c), file in free air, simulated plant.\n"
    "  --speed MM_S     mean patient speed (default 2.5)\n"
    "  --duration S     simulated seconds (default 60)\n"
    "  --seed N         noise seed (default 1)\n"
    "  --inner-hz HZ    inner-loop rate (default 100)\n"
    "  --trace FILE     per-tick CSV trace\n";

bool parseDouble(const char* s, double* out) {
  char* end = nullptr;
  *out = std::strtod(s, &end);
  return end != s && *end == '\0';
}

int usageError(const char* msg, const char* arg) {
  std::fprintf(stderr, "dentibot: %s%s\n\n%s", msg, arg, kUsage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  dentibot::firmware::TrackingDemoConfig cfg;
  cfg.progress = stdout;
  const char* trace_path = nullptr;
  int i = 1;
  if (i < argc && std::strcmp(argv[i], "demo") == 0) ++i;
  for (; i < argc; ++i) {
    const char* a = argv[i];
    if (std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (i + 1 >= argc) return usageError("missing value for ", a);
    double v = 0.0;
    if (std::strcmp(a, "--trace") == 0) {
      trace_path = argv[++i];
      continue;
    }
    if (!parseDouble(argv[i + 1], &v)) return usageError("bad number for ", a);
    ++i;
    if (std::strcmp(a, "--speed") == 0 && v > 0 && v <= 50) {
      cfg.patient_speed = v * 1e-3;
    } else if (std::strcmp(a, "--duration") == 0 && v > 0) {
      cfg.duration = v;
    } else if (std::strcmp(a, "--seed") == 0 && v >= 0) {
      cfg.seed = static_cast<std::uint32_t>(v);
    } else if (std::strcmp(a, "--inner-hz") == 0 && v >= 20 && v <= 5000) {
      cfg.inner_rate_hz = v;
    } else {
      return usageError("bad option or value: ", a);
    }
  }
  std::FILE* trace = nullptr;
  if (trace_path != nullptr) {
    trace = std::fopen(trace_path, "w");
    if (trace == nullptr) return usageError("cannot write ", trace_path);
    cfg.trace_csv = trace;
  }
  std::printf("DentiBot control-core demo: patient at %.2f mm/s on the slanted circle, %.0f s simulated, inner loop %.0f Hz\n",
              cfg.patient_speed * 1e3, cfg.duration, cfg.inner_rate_hz);
  const auto r = dentibot::firmware::runTrackingDemo(cfg);
  if (trace != nullptr) std::fclose(trace);
  std::printf("\nresult over %u ticks:\n", r.ticks);
  std::printf("  tracking error (true tooth pose vs recorded): RMS %.3f mm, max %.3f mm; rotation RMS %.3f deg, max %.3f deg\n",
              r.rms_translation_error * 1e3, r.max_translation_error * 1e3,
              dentibot::control::radToDeg(r.rms_rotation_error), dentibot::control::radToDeg(r.max_rotation_error));
  std::printf("  P-loop lag estimate v / k_p = %.3f mm; S3 limit 2 mm: %s\n", r.predicted_lag_error * 1e3,
              r.max_translation_error <= 2e-3 ? "met" : "NOT met");
  std::printf("  PTM solves not converged: %u; worst arm Jacobian condition %.1f\n", r.ptm_failures, r.max_condition);
  return r.max_translation_error <= 2e-3 && r.ptm_failures == 0 ? 0 : 1;
}
