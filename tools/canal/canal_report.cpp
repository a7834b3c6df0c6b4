// The model file and the Markdown report of an extraction.
#include <cstdio>
#include <string>

#include "canal_pipeline.h"

namespace dentibot::canal {

namespace {

std::string num(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string triple(const std::array<double, 3>& a, const char* f = "%.4f") {
  return num(f, a[0]) + " " + num(f, a[1]) + " " + num(f, a[2]);
}

}  // namespace

std::string modelFileText(const CanalExtraction& e, const std::string& command) {
  const control::CanalModel& m = e.model;
  std::string t;
  t += "# Canal model (control/canal_path.h): name length_mm entrance_radius_mm apex_radius_mm g1..g7 h1..h7 radius_exponent\n";
  t += "# made by: " + command + "\n";
  t += "# from: " + e.input.format + ", " + std::to_string(e.input.files) + " files, voxel " + triple(e.input.spacing_mm, "%.5f") + " mm\n";
  t += "# {P}: origin " + triple(e.origin_P_scan_mm) + " mm in the scan's frame, z along " + triple(e.axis, "%.6f") +
       " (" + num("%.2f", e.tilt_deg) + " deg from the slice normal)\n";
  t += "# path fit residual: rms " + num("%.1f", e.fit_rms_um) + " um, max " + num("%.1f", e.fit_max_um) +
       " um; canal volume " + num("%.4f", e.volume_mm3) + " mm^3\n";
  std::string line = m.name;
  line += " " + num("%.6f", m.length_mm) + " " + num("%.6f", m.entrance_radius_mm) + " " + num("%.6f", m.apex_radius_mm);
  for (double c : m.g) line += " " + num("%.10e", c);
  for (double c : m.h) line += " " + num("%.10e", c);
  line += " " + num("%.4f", m.radius_exponent);
  t += line + "\n";
  return t;
}

std::string reportText(const CanalExtraction& e, const std::string& command) {
  std::string t;
  t += "# Canal extraction report\n\n";
  t += "`" + command + "`\n\n";
  t += "| item | value |\n|---|---|\n";
  t += "| input | " + e.input.format + ", " + std::to_string(e.input.files) + " files |\n";
  if (!e.input.series_uid.empty()) t += "| DICOM series | " + e.input.series_uid + " |\n";
  t += "| voxel [mm] | " + triple(e.input.spacing_mm, "%.5f") + " |\n";
  t += "| tooth axis (scan frame) | " + triple(e.axis, "%.5f") + ", " + num("%.2f", e.tilt_deg) + " deg from the slice normal" +
       (e.resampled ? ", volume resampled along it" : ", slices used as scanned") + " |\n";
  t += "| threshold | " + num("%.1f", e.threshold) + (e.otsu ? " (Otsu)" : " (given)") + "; air " + num("%.0f", e.air_mean) +
       ", dentin " + num("%.0f", e.dentin_mean) + " |\n";
  t += "| Canny | variance 1 px^2, thresholds " + num("%.0f", e.canny_lower) + " / " + num("%.0f", e.canny_upper) + " per px |\n";
  t += "| entrance | slice " + std::to_string(e.entrance_slice) + " (the access cavity's floor); {P} origin " +
       triple(e.origin_P_scan_mm) + " mm in the scan's frame |\n";
  t += "| apex | slice " + std::to_string(e.apex_slice) + ", " + num("%.3f", e.apex_depth_mm) + " mm below the entrance |\n";
  t += "| canal length (arc length) [mm] | " + num("%.3f", e.length_mm) + " |\n";
  t += "| canal volume [mm^3] | " + num("%.4f", e.volume_mm3) + " |\n";
  t += "| path fit residual [um] | rms " + num("%.2f", e.fit_rms_um) + ", max " + num("%.2f", e.fit_max_um) + " (bound " +
       num("%.1f", e.residual_bound_um) + ") |\n";
  t += "| radius r_apex + (r_entrance - r_apex) (1 - s/L)^p [mm] | entrance " + num("%.4f", e.model.entrance_radius_mm) +
       ", apex " + num("%.4f", e.model.apex_radius_mm) + ", p " + num("%.3f", e.model.radius_exponent) +
       ", rms of the profile about it " + num("%.1f", e.radius_fit_rms_um) + " um |\n";
  t += "| Canny contour vs section | contour radius - area radius: " + num("%.1f", e.contour_offset_um) + " um on average |\n";
  t += "| other voids | " + std::to_string(e.voids.size()) + " |\n\n";
  if (!e.voids.empty()) {
    t += "Voids that are not the canal (closed hollows in the dentin):\n\n| voxels | volume [mm^3] | centre (oriented frame) [mm] |\n|---:|---:|---|\n";
    for (const Void& v : e.voids) t += "| " + std::to_string(v.voxels) + " | " + num("%.5f", v.volume_mm3) + " | " + triple(v.centre_mm, "%.3f") + " |\n";
    t += "\n";
  }
  t += "Polynomials of the path in {P} (z in mm gives mm), x(z) = g1 z^6 + ... + g7:\n\n| | 1 | 2 | 3 | 4 | 5 | 6 | 7 |\n|---|---|---|---|---|---|---|---|\n| g |";
  for (double c : e.model.g) t += " " + num("%.4e", c) + " |";
  t += "\n| h |";
  for (double c : e.model.h) t += " " + num("%.4e", c) + " |";
  t += "\n\nRadius profile along the path (every 0.5 mm of depth):\n\n| depth z [mm] | section area [mm^2] | radius [mm] | Canny contour radius [mm] | contour pixels | fit residual x / y [um] |\n|---:|---:|---:|---:|---:|---|\n";
  double next = 0.0;
  for (const SliceSection& s : e.sections) {
    if (s.z_mm + 1e-9 < next) continue;
    next += 0.5;
    t += "| " + num("%.2f", s.z_mm) + " | " + num("%.4f", s.area_mm2) + " | " + num("%.4f", s.radius_mm) + " | " +
         num("%.4f", s.contour_radius_mm) + " | " + std::to_string(s.contour_points) + " | " + num("%.1f", s.fit_dx_um) + " / " +
         num("%.1f", s.fit_dy_um) + " |\n";
  }
  return t;
}

}  // namespace dentibot::canal
