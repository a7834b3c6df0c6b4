// Closed-form minimum distance between two line segments (strings, prism
// edges). Exact up to rounding; handles parallel and degenerate segments.
#pragma once

#include "dentibot/control/spatial.h"

namespace dentibot::control {

struct SegmentDistance {
  double distance;  // m
  double s;         // parameter of the closest point on the first segment, [0, 1]
  double t;         // same on the second segment
};

SegmentDistance segmentDistance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1);

}  // namespace dentibot::control
