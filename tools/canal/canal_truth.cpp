// An extraction against the truth a phantom was scanned from (its scan.txt):
// how the pipeline's figures differ from the geometry, for the tables of
// docs/canal-pipeline.md.
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "canal_pipeline.h"
#include "dentibot/sim/micro_ct.h"

namespace dentibot::canal {

TruthComparison compareWithTruth(const CanalExtraction& e, const std::string& scan_txt) {
  std::ifstream in(scan_txt);
  if (!in) throw CanalError(scan_txt + ": cannot be read (the phantom's scan.txt)");
  std::map<std::string, std::string> kv;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t eq = line.find(" = ");
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 3);
  }
  for (const char* key : {"voxel_mm", "size_voxels", "entrance_mm", "tilt_deg", "true_length_mm", "true_volume_mm3", "canal_model"}) {
    if (kv.find(key) == kv.end()) throw CanalError(scan_txt + ": no " + std::string(key) + " (not a phantom's scan.txt)");
  }
  sim::ScanGeometry g;
  double ex = 0, ey = 0, ez = 0, tilt_deg = 0;
  std::istringstream(kv["voxel_mm"]) >> g.voxel;
  g.voxel *= 1e-3;
  std::istringstream(kv["size_voxels"]) >> g.nx >> g.ny >> g.nz;
  std::istringstream(kv["entrance_mm"]) >> ex >> ey >> ez;
  std::istringstream(kv["tilt_deg"]) >> tilt_deg;
  g.entrance_V = control::Vec3(ex, ey, ez) * 1e-3;
  g.tilt = tilt_deg * 3.14159265358979323846 / 180.0;
  control::CanalModel truth;
  if (!control::parseCanalModel(kv["canal_model"].c_str(), truth)) throw CanalError(scan_txt + ": its canal_model line is malformed");
  TruthComparison c;
  c.true_length_mm = std::stod(kv["true_length_mm"]);
  c.true_volume_mm3 = std::stod(kv["true_volume_mm3"]);
  // A slice stack's frame has its origin at the first voxel's centre; a
  // DICOM series carries the scan's own positions.
  const control::Vec3 origin = e.input.format == "DICOM" ? control::Vec3::Zero() : g.voxelCentre(0, 0, 0);
  const double apex = truth.apexDepth();
  std::vector<control::Vec3> path;
  for (int i = 0; i <= 4000; ++i) path.push_back(g.pathInScan(truth, apex * i / 4000.0) - origin);
  for (int i = 0; i <= 400; ++i) {
    const auto p = pathPointInScan(e, e.apex_depth_mm * i / 400.0);
    const control::Vec3 q(p[0] * 1e-3, p[1] * 1e-3, p[2] * 1e-3);
    double best = 1.0;
    for (const auto& t : path) best = std::min(best, (q - t).norm());
    c.max_centre_deviation_um = std::max(c.max_centre_deviation_um, best * 1e6);
  }
  c.voxel_um = g.voxel * 1e6;
  return c;
}

}  // namespace dentibot::canal
