// A simulated micro-CT scan of a tooth with its root canal: the input of the
// preoperative pipeline (SPEC 9, tools/canal) made from a known geometry, so
// that the pipeline can be checked against the truth, and the simulator can
// scan a canal before and after shaping the way the pre-clinical evaluation
// measures it (SPEC 11.4).
//
// The geometry, in the scan's frame {V} (x, y across the slices, z from the
// first slice towards the apex; origin at the centre of the first slice):
// - the tooth: a straight truncated cone about the z axis from the crown's
//   top face (the first slices are air above it) past the apex, wide enough
//   to hold the whole canal with a margin of dentin;
// - the access cavity: a cylinder drilled from the top face down to the
//   canal entrance, wider than the canal, with a flat floor;
// - the canal: a tube about its central path (the canal model's x(z), y(z)
//   in {P}; {P}'s origin, the entrance, lies on the z axis of {V} below the
//   top face) whose radius at each depth comes from a profile (the model's
//   linear taper, or a shaped canal's samples), closed at the apex;
// - an unrelated void: a small sphere in the dentin, away from the canal.
// The imaging: the occupancy of each voxel from the signed distance to the
// material's surface (a linear ramp over one voxel: partial volume), the
// dentin's intensity lower towards the tooth's centre (cupping, as beam
// hardening gives), Gaussian noise, 16-bit values.
//
// Host tools only (the scan is a start-up or post-run product); units: m.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dentibot/control/canal_path.h"
#include "dentibot/control/spatial.h"

namespace dentibot::sim {

struct ToothPhantom {
  control::CanalModel canal;              // central path and length ({P})
  // The canal's radius at depth z (m, from the entrance), from the entrance
  // (first sample) to the apex depth (last sample), equally spaced; empty:
  // the model's linear taper.
  std::vector<double> radius_samples;
  double crown_height = 1.5e-3;           // m, top face to the canal entrance
  double access_radius = 0.9e-3;          // m, the access cavity
  double root_beyond_apex = 0.6e-3;       // m of dentin below the apex
  double dentin_margin = 0.7e-3;          // m, at least around the canal
  double top_radius = 2.2e-3;             // m, the crown's top face (at least)
  double air_above = 0.2e-3;              // m of air above the top face
  // The unrelated void: at this fraction of the canal's depth, this far
  // beside the canal's path (m), of this radius; radius 0: none.
  double void_depth_fraction = 0.45;
  double void_offset = 0.55e-3;
  double void_radius = 0.08e-3;

  // The radius at depth z (m).
  double radiusAtDepth(double z) const;
  // Widens the access cavity to 1.6 times the canal's widest radius in its
  // first millimetre (a cavity as a dentist cuts it, wider than the orifice:
  // its floor is what the pipeline finds as the entrance).
  void fitAccessCavity();
};

struct ScannerConfig {
  double voxel = 20e-6;            // m, isotropic
  double air_level = 1000.0;       // mean value of air
  double dentin_level = 20000.0;   // mean value of dentin at the tooth's surface
  double cupping = 0.15;           // fraction darker at the tooth's centre
  double noise_sigma = 800.0;      // Gaussian, in value units
  // The tooth's long axis leans this far from the slice normal (rad, a
  // rotation about x through the entrance): a scan not aligned with the tooth.
  double tilt = 0.0;
  std::uint64_t seed = 1;
};

// The scan's size and where the canal lies in it.
struct ScanGeometry {
  int nx = 0, ny = 0, nz = 0;
  double voxel = 0.0;              // m
  control::Vec3 entrance_V = control::Vec3::Zero();  // {P}'s origin in {V}, m
  double top_face_z = 0.0;         // m in {V}
  double tooth_bottom_z = 0.0;     // m in {V}
  double apex_depth = 0.0;         // m in {P}

  double tilt = 0.0;               // rad about x through the entrance

  // The centre of voxel (i, j, k) in {V}.
  control::Vec3 voxelCentre(int i, int j, int k) const;
  // A point of the tooth (its own frame, untilted) in {V}, and back.
  control::Vec3 toScan(const control::Vec3& tooth_point) const;
  control::Vec3 toTooth(const control::Vec3& scan_point) const;
  // The canal's central path at depth z (m) in {V}.
  control::Vec3 pathInScan(const control::CanalModel& canal, double z) const;
};

ScanGeometry scanGeometry(const ToothPhantom& tooth, const ScannerConfig& scanner);

// The canal's true volume (m^3) from the entrance to the apex, by
// integrating the cross-section pi r^2 along the path (the apex cap
// excluded), and its length (the model's).
double trueCanalVolume(const ToothPhantom& tooth);

// Scans slice by slice: slice(k, values) gets nx*ny values (x fastest).
// False with the reason when a slice consumer fails or the geometry does not
// fit (error names it).
using SliceSink = std::function<bool(int k, const std::vector<std::uint16_t>& values, std::string& error)>;
bool scanTooth(const ToothPhantom& tooth, const ScannerConfig& scanner, const SliceSink& slice, std::string& error);

// Writes a slice as a 16-bit greyscale PNG (libpng); false with the reason.
bool writePng16(const std::string& path, int width, int height, const std::vector<std::uint16_t>& values,
                std::string& error);

// Scans the tooth into DIR as slice_0000.png, slice_0001.png, ... and
// scan.txt (voxel size, the geometry, the truth): the slice stack the
// pipeline reads with --spacing. DIR is created; existing slices are never
// overwritten (false with the reason).
bool writePngStack(const ToothPhantom& tooth, const ScannerConfig& scanner, const std::string& dir,
                   std::string& error);

// The text of scan.txt: key = value lines (the voxel size in mm, the size in
// voxels, the entrance in {V}, the canal model line, true length and volume).
std::string scanDescription(const ToothPhantom& tooth, const ScannerConfig& scanner);

}  // namespace dentibot::sim
