#include "dentibot/control/canal_path.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace dentibot::control {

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

}  // namespace

Vec3 CanalModel::centre(double z) const {
  const double zm = z * 1e3;
  return Vec3(poly(g, zm) * 1e-3, poly(h, zm) * 1e-3, z);
}

Vec3 CanalModel::tangent(double z) const {
  const double zm = z * 1e3;
  return Vec3(dpoly(g, zm), dpoly(h, zm), 1.0).normalized();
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
  const double w = radius_exponent == 1.0 ? 1.0 - f : std::pow(1.0 - f, radius_exponent);
  return (apex_radius_mm + w * (entrance_radius_mm - apex_radius_mm)) * 1e-3;
}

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
  const auto skipSpace = [&p]() {
    while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n') ++p;
  };
  skipSpace();
  if (*p != '\0' && *p != '#') {  // the optional radius exponent
    char* end = nullptr;
    m.radius_exponent = std::strtod(p, &end);
    if (end == p || !std::isfinite(m.radius_exponent)) return false;
    p = end;
    skipSpace();
  }
  if (*p != '\0' && *p != '#') return false;  // more than the 18 numbers
  std::memcpy(m.name, name, sizeof m.name);
  m.length_mm = v[0];
  m.entrance_radius_mm = v[1];
  m.apex_radius_mm = v[2];
  for (std::size_t i = 0; i < 7; ++i) {
    m.g[i] = v[3 + i];
    m.h[i] = v[10 + i];
  }
  if (!(m.length_mm > 0) || !(m.entrance_radius_mm > 0) || !(m.apex_radius_mm > 0) || !(m.radius_exponent > 0)) return false;
  out = m;
  return true;
}

double insertionDepth(const CanalModel& canal, const Vec3& tip_P) {
  if (tip_P.z() <= 0.0) return tip_P.z();
  const double length = canal.length_mm * 1e-3;
  const double apex = canal.apexDepth();
  return tip_P.z() >= apex ? length : std::fmin(length, canal.arcLengthTo(tip_P.z()));
}

}  // namespace dentibot::control
