#include "dentibot/sim/file_size.h"

#include <algorithm>
#include <cmath>

namespace dentibot::sim {

namespace {

void setName(FileSize& f, const char* n) {
  for (int i = 0; i < 3 && n[i] != '\0'; ++i) f.name[i] = n[i];
}

// Shaper: d(u) = d0 + t0 u + b u^2 (u in mm), b so that D14 = 1.20 mm.
FileSize shaper(const char* n, double d0_mm, double t0) {
  FileSize f;
  setName(f, n);
  const double b = (1.20 - d0_mm - t0 * 14.0) / (14.0 * 14.0);
  for (int k = 0; k < FileSize::kKnots; ++k) f.diameter[static_cast<std::size_t>(k)] = (d0_mm + t0 * k + b * k * k) * 1e-3;
  return f;
}

// SX: 3.5 % to D1, then steeply (D9 at 1.10 mm), then flat to 1.20 mm at D14.
FileSize auxiliaryShaper() {
  FileSize f;
  setName(f, "SX");
  for (int k = 0; k < FileSize::kKnots; ++k) {
    double d;
    if (k <= 1) {
      d = 0.19 + 0.035 * k;
    } else if (k <= 9) {
      d = 0.225 + (1.10 - 0.225) * (k - 1) / 8.0;
    } else {
      d = 1.10 + (1.20 - 1.10) * (k - 9) / 5.0;
    }
    f.diameter[static_cast<std::size_t>(k)] = d * 1e-3;
  }
  return f;
}

// Finisher: d0 + t_a u to D3, then a taper falling linearly from t_a to 2 % at D14.
FileSize finisher(const char* n, double d0_mm, double t_a) {
  FileSize f;
  setName(f, n);
  const double t_end = 0.02;
  for (int k = 0; k < FileSize::kKnots; ++k) {
    double d = d0_mm + t_a * std::min(k, 3);
    if (k > 3) {
      const double x = k - 3.0;
      d += t_a * x - (t_a - t_end) * x * x / (2.0 * 11.0);
    }
    f.diameter[static_cast<std::size_t>(k)] = d * 1e-3;
  }
  return f;
}

FileSize finish(FileSize f) {
  f.tip_diameter = f.diameter[0];
  f.taper = (f.diameter[1] - f.diameter[0]) / 1e-3;
  return f;
}

// Built once, before main (no function-local static).
const std::array<FileSize, 6> kSizes{{
    finish(auxiliaryShaper()),
    finish(shaper("S1", 0.17, 0.02)),
    finish(shaper("S2", 0.20, 0.04)),
    finish(finisher("F1", 0.20, 0.07)),
    finish(finisher("F2", 0.25, 0.08)),
    finish(finisher("F3", 0.30, 0.09)),
}};

const std::array<FileSize, 6>& sizes() { return kSizes; }

}  // namespace

double FileSize::radiusFromTip(double u) const {
  const double v = std::clamp(u, 0.0, working_length);
  if (diameter[0] <= 0.0) return 0.5 * std::fmin(max_diameter, tip_diameter + taper * v);
  const double x = v / 1e-3;  // mm
  const int k = std::min(kKnots - 2, static_cast<int>(x));
  const double t = x - k;
  double d = diameter[static_cast<std::size_t>(k)] * (1.0 - t) + diameter[static_cast<std::size_t>(k + 1)] * t;
  if (x > kKnots - 1) {  // beyond D14: on at the last segment's taper
    d = diameter[kKnots - 1] + (diameter[kKnots - 1] - diameter[kKnots - 2]) * (x - (kKnots - 1));
  }
  return 0.5 * std::fmin(max_diameter, d);
}

const FileSize* findFileSize(const char* name) {
  for (const FileSize& f : sizes()) {
    if (f.name[0] == name[0] && f.name[1] == name[1] && f.name[2] == name[2] && (name[2] == '\0' || name[3] == '\0')) {
      return &f;
    }
  }
  return nullptr;
}
int fileSizeCount() { return static_cast<int>(sizes().size()); }
const FileSize& fileSizeAt(int i) { return sizes()[static_cast<std::size_t>(i)]; }

}  // namespace dentibot::sim
