#include "dentibot/sim/canal_model.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace dentibot::sim {

namespace {

double poly(const std::array<double, 7>& c, double z_mm) {
  double v = 0.0;
  for (double k : c) v = v * z_mm + k;
  return v;
}

double dpoly(const std::array<double, 7>& c, double z_mm) {
  double v = 0.0;
  for (int i = 0; i < 6; ++i) v = v * z_mm + (6 - i) * c[static_cast<std::size_t>(i)];
  return v;
}

// Curved canals: x(z) = a z^2 + b z^3 (mm), y(z) = c z^2; lengths and radii
// per the model classes of SPEC 11.4 (our values; docs/canal-models.md).
constexpr CanalModel make(const char* n, double len, double r0, double r1, double a, double b, double c) {
  CanalModel m{};
  for (int i = 0; i < 15 && n[i] != '\0'; ++i) m.name[i] = n[i];
  m.length_mm = len;
  m.entrance_radius_mm = r0;
  m.apex_radius_mm = r1;
  m.g = {0, 0, 0, b, a, 0, 0};
  m.h = {0, 0, 0, 0, c, 0, 0};
  return m;
}

constexpr std::array<CanalModel, 11> kModels{{
    make("A1", 10.7, 0.45, 0.10, 0.0080, 0.00030, 0.0020),
    make("A2", 11.2, 0.48, 0.12, 0.0070, 0.00045, -0.0030),
    make("A3", 11.6, 0.50, 0.10, 0.0095, 0.00020, 0.0015),
    make("A4", 12.0, 0.46, 0.15, 0.0060, 0.00060, 0.0040),
    make("A5", 12.3, 0.52, 0.12, 0.0085, 0.00035, -0.0025),
    make("B1", 8.0, 0.70, 0.25, 0.0030, 0.00010, 0.0010),
    make("B2", 10.5, 0.72, 0.20, 0.0025, 0.00015, -0.0015),
    make("B3", 12.0, 0.75, 0.30, 0.0020, 0.00012, 0.0012),
    make("B4", 13.5, 0.68, 0.18, 0.0035, 0.00008, -0.0008),
    make("B5", 15.0, 0.74, 0.22, 0.0015, 0.00010, 0.0020),
    // The linear platform's block of the parameter experiments (SPEC 11.1):
    // a straight conical hole as deep as the file's working part.
    make("L1", 16.0, 0.75, 0.30, 0.0, 0.0, 0.0),
}};

}  // namespace

control::Vec3 CanalModel::centre(double z) const {
  const double zm = z * 1e3;
  return control::Vec3(poly(g, zm) * 1e-3, poly(h, zm) * 1e-3, z);
}

control::Vec3 CanalModel::tangent(double z) const {
  const double zm = z * 1e3;
  return control::Vec3(dpoly(g, zm), dpoly(h, zm), 1.0).normalized();
}

double CanalModel::arcLengthTo(double z) const {
  // Simpson's rule on sqrt(1 + x'^2 + y'^2).
  const int n = 64;
  const double hstep = z / n;
  double s = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double zm = i * hstep * 1e3;
    const double dx = dpoly(g, zm), dy = dpoly(h, zm);
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    s += w * std::sqrt(1.0 + dx * dx + dy * dy);
  }
  return s * hstep / 3.0;
}

double CanalModel::depthAtArcLength(double s) const {
  double z = s;  // the path is nearly straight: z <= s
  for (int i = 0; i < 30; ++i) {
    const double f = arcLengthTo(z) - s;
    const double zm = z * 1e3;
    const double dx = dpoly(g, zm), dy = dpoly(h, zm);
    const double step = f / std::sqrt(1.0 + dx * dx + dy * dy);
    z -= step;
    if (std::fabs(step) < 1e-12) break;
  }
  return z;
}

double CanalModel::radiusAtDepth(double z) const {
  const double L = length_mm * 1e-3;
  if (!(L > 0)) return entrance_radius_mm * 1e-3;
  const double s = z <= 0 ? 0.0 : arcLengthTo(z);
  const double f = std::fmin(1.0, s / L);
  return (entrance_radius_mm + f * (apex_radius_mm - entrance_radius_mm)) * 1e-3;
}

const CanalModel* findCanalModel(const char* name) {
  for (const CanalModel& m : kModels)
    if (std::strcmp(m.name, name) == 0) return &m;
  return nullptr;
}

int canalModelCount() { return static_cast<int>(kModels.size()); }
const CanalModel& canalModelAt(int i) { return kModels[static_cast<std::size_t>(i)]; }

bool parseCanalModel(const char* line, CanalModel& out) {
  CanalModel m{};
  char name[16] = {};
  double v[17];
  int consumed = 0;
  if (std::sscanf(line, " %15s%n", name, &consumed) != 1 || name[0] == '#') return false;
  const char* p = line + consumed;
  for (double& x : v) {
    char* end = nullptr;
    x = std::strtod(p, &end);
    if (end == p || !std::isfinite(x)) return false;
    p = end;
  }
  std::memcpy(m.name, name, sizeof m.name);
  m.length_mm = v[0];
  m.entrance_radius_mm = v[1];
  m.apex_radius_mm = v[2];
  for (std::size_t i = 0; i < 7; ++i) {
    m.g[i] = v[3 + i];
    m.h[i] = v[10 + i];
  }
  if (!(m.length_mm > 0) || !(m.entrance_radius_mm > 0) || !(m.apex_radius_mm > 0)) return false;
  out = m;
  return true;
}

}  // namespace dentibot::sim
