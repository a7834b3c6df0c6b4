// A root canal in the tooth frame {P} (origin at the canal entrance, z into
// the tooth), as the preoperative CT pipeline describes it (SPEC 9): the
// central path x(z), y(z) as sixth-order polynomials, a radius that narrows
// along the path from the entrance to the apex, and the canal length (arc
// length of the path). At arc length s of a canal of length L the radius is
//   r(s) = r_apex + (r_entrance - r_apex) (1 - s / L)^p,
// p = radius_exponent: 1 narrows linearly; above 1 the coronal part flares
// and the middle and apical parts stay narrow, as in a scanned canal. The controller measures the live
// insertion depth along this path; the simulator builds its canal from it.
//
// Coefficients are in the domain's units: z in mm gives x, y in mm
// (x(z) = g[0] z^6 + g[1] z^5 + ... + g[6]); the accessors take and return
// metres. File format (one model per line, '#' starts a comment):
//   name length_mm entrance_radius_mm apex_radius_mm g1 .. g7 h1 .. h7 [p]
// (p, the radius exponent, may be left out: 1).
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/control/spatial.h"

namespace dentibot::control {

struct CanalModel {
  char name[16] = {};
  double length_mm = 0.0;
  double entrance_radius_mm = 0.0;
  double apex_radius_mm = 0.0;
  double radius_exponent = 1.0;  // p of r(s) above
  std::array<double, 7> g{};  // x(z)
  std::array<double, 7> h{};  // y(z)

  Vec3 centre(double z_m) const;      // point of the path at depth z, {P}
  Vec3 tangent(double z_m) const;     // unit
  double arcLengthTo(double z_m) const;       // m, from the entrance
  double depthAtArcLength(double s_m) const;  // z where the path reaches arc length s
  double radiusAtDepth(double z_m) const;     // m, canal radius at the path point of depth z
  double apexDepth() const { return depthAtArcLength(length_mm * 1e-3); }
};

// Parses one line of the file format; false on a malformed line.
bool parseCanalModel(const char* line, CanalModel& out);

// Live insertion depth of a tip at tip_P (in {P}): the arc length of the
// path down to the tip's depth, negative (the plain height) above the
// entrance, the canal length at most.
double insertionDepth(const CanalModel& canal, const Vec3& tip_P);

}  // namespace dentibot::control
