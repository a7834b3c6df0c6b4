// ProTaper-like rotary files (SPEC 1): the diameter along the working part
// as a table at whole millimetres from the tip (D0 ... D14), linear between
// them, capped at the 1.2 mm shaft; 16 mm working part.
//
// The shapes follow the system's published design, in our approximation
// (docs/file-model.md): the shaping files S1 and S2 have small tips and a
// taper that grows towards the shank (they cut with their coronal blades),
// SX grows fastest between D1 and D9; the finishing files F1, F2, F3 have a
// fixed apical taper (7, 8, 9 %) from D0 to D3 and a decreasing one above
// (they cut at their tips and leave the coronal part alone). Units: m.
#pragma once

#include <array>

namespace dentibot::sim {

struct FileSize {
  static constexpr int kKnots = 15;  // D0 ... D14, 1 mm apart
  char name[4] = {};
  double tip_diameter = 0.0;  // m, D0
  double taper = 0.0;         // diameter per length at the tip (D0 to D1)
  double max_diameter = 1.2e-3;
  double working_length = 16e-3;
  // Diameters at D0 ... D14 (m); all zero: linear from tip_diameter at `taper`.
  std::array<double, kKnots> diameter{};
  // Radius at distance u from the tip along the working part.
  double radiusFromTip(double u) const;
};
const FileSize* findFileSize(const char* name);  // SX, S1, S2, F1, F2, F3
int fileSizeCount();
const FileSize& fileSizeAt(int index);

}  // namespace dentibot::sim
