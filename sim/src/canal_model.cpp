#include "dentibot/sim/canal_model.h"

#include <array>
#include <cstring>

namespace dentibot::sim {

namespace {

// Curved canals: x(z) = a z^2 + b z^3 (mm), y(z) = c z^2. The lengths and
// volumes are SPEC 11.4's scans; the apex radius and the radius exponent p
// are our choice per model class, and the entrance radius follows from the
// volume (docs/canal-models.md).
constexpr CanalModel make(const char* n, double len, double r0, double r1, double p, double a, double b, double c) {
  CanalModel m{};
  for (int i = 0; i < 15 && n[i] != '\0'; ++i) m.name[i] = n[i];
  m.length_mm = len;
  m.entrance_radius_mm = r0;
  m.apex_radius_mm = r1;
  m.radius_exponent = p;
  m.g = {0, 0, 0, b, a, 0, 0};
  m.h = {0, 0, 0, 0, c, 0, 0};
  return m;
}

constexpr std::array<CanalModel, 11> kModels{{
    make("A1", 10.76, 0.3321, 0.100, 1.0, 0.0080, 0.00030, 0.0020),
    make("A2", 11.88, 0.2442, 0.100, 1.0, 0.0070, 0.00045, -0.0030),
    make("A3", 11.39, 0.2659, 0.100, 1.0, 0.0095, 0.00020, 0.0015),
    make("A4", 12.02, 0.2658, 0.100, 1.0, 0.0060, 0.00060, 0.0040),
    make("A5", 12.21, 0.2766, 0.100, 1.0, 0.0085, 0.00035, -0.0025),
    make("B1", 8.03, 0.8792, 0.120, 2.5, 0.0030, 0.00010, 0.0010),
    make("B2", 9.08, 0.8229, 0.110, 2.5, 0.0025, 0.00015, -0.0015),
    make("B3", 13.74, 1.6485, 0.150, 3.5, 0.0020, 0.00012, 0.0012),
    make("B4", 12.84, 1.1572, 0.120, 3.0, 0.0035, 0.00008, -0.0008),
    make("B5", 14.63, 1.0558, 0.130, 3.0, 0.0015, 0.00010, 0.0020),
    // The linear platform's block of the parameter experiments (SPEC 11.1):
    // a straight conical hole as deep as the file's working part.
    make("L1", 16.0, 0.75, 0.30, 1.0, 0.0, 0.0, 0.0),
}};

}  // namespace

const CanalModel* findCanalModel(const char* name) {
  for (const CanalModel& m : kModels)
    if (std::strcmp(m.name, name) == 0) return &m;
  return nullptr;
}

int canalModelCount() { return static_cast<int>(kModels.size()); }
const CanalModel& canalModelAt(int i) { return kModels[static_cast<std::size_t>(i)]; }

}  // namespace dentibot::sim
