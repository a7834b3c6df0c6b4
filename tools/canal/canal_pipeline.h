// The preoperative pipeline of SPEC 9: a micro-CT volume of the tooth in,
// the canal model the controller and the simulator load out
// (control/canal_path.h, docs/canal-pipeline.md).
//
//   read       a DICOM series (ITK's GDCM reader; spacing from the series,
//              which must be uniform) or a stack of PNG/TIFF slices in
//              file-name order with the voxel size given
//   orient     the canal's principal axis (or a given axis) becomes z: the
//              volume is resampled about the entrance when the axis leans
//              more than kResampleAboveDeg from the slice normal
//   threshold  Otsu's level over the volume, or a given one: dentin / air
//   hollows    per slice, the air that the dentin encloses (holes: not the
//              air around the tooth); stacked in 3D into connected hollows;
//              the canal is the one open to the tooth's top face (through
//              the access cavity), the others are voids, reported
//   entrance   the floor of the access cavity: where the hollow's
//              cross-section falls from the cavity's to the canal's
//   contours   per slice, Canny's edges of the canal's wall (ITK) in a
//              window about the canal
//   path       per-slice centroids of the canal's section, least-squares
//              sixth-order polynomials x(z), y(z) with their residuals;
//              the arc length to the apex is the canal length
//   profile    the radius along the path from the section areas (a slanted
//              cut's area times the cosine of the path's slope); the
//              model's linear taper is the least-squares line through it
//   volume     the sections' areas times the slice spacing, entrance to apex
//
// Host program: ITK's exceptions are caught and turned into a CanalError
// naming the input and the step.
#pragma once

#include <itkImage.h>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "canal_errors.h"
#include "dentibot/control/canal_path.h"

namespace dentibot::canal {

using Volume = itk::Image<float, 3>;
using LabelVolume = itk::Image<unsigned short, 3>;


constexpr double kResampleAboveDeg = 1.0;

struct ReadOptions {
  // mm; all three > 0 for a slice stack (required), or to override a DICOM
  // series' own spacing.
  std::array<double, 3> spacing_mm{0, 0, 0};
  bool flip = false;  // the opening towards the last slice
};

struct ScanInput {
  Volume::Pointer image;
  std::string format;        // "DICOM" or "PNG slices" / "TIFF slices"
  int files = 0;
  std::array<double, 3> spacing_mm{};
  std::string series_uid;    // DICOM
};

// Reads DIR (a directory with a DICOM series or a slice stack).
ScanInput readScan(const std::string& dir, const ReadOptions& options);

struct ExtractOptions {
  double threshold = std::numeric_limits<double>::quiet_NaN();  // NaN: Otsu
  // The tooth's long axis in the scan's frame; zero: the canal's principal
  // axis; "volume" (use_volume_axis): the slices as scanned.
  std::array<double, 3> axis{0, 0, 0};
  bool use_volume_axis = false;
  double entrance_depth_mm = std::numeric_limits<double>::quiet_NaN();  // along z from the first slice; NaN: found
  double max_residual_um = 0.0;  // bound of the fit's largest residual; 0: 3 voxels
  std::string name = "CT1";
};

struct SliceSection {
  int slice = 0;
  double z_mm = 0;                 // depth below the entrance ({P}), slice centre
  double area_mm2 = 0;             // the section's area in the slice plane
  double cx_mm = 0, cy_mm = 0;     // centroid in the oriented frame (before the shift to {P})
  double radius_mm = 0;            // perpendicular radius (area and slope)
  double contour_radius_mm = 0;    // mean distance of the Canny contour from the centroid
  int contour_points = 0;
  std::vector<std::array<int, 2>> contour;  // Canny pixels (i, j) of the wall
  double fit_dx_um = 0, fit_dy_um = 0;      // residual of the path fit
};

struct Void {
  int voxels = 0;
  double volume_mm3 = 0;
  std::array<double, 3> centre_mm{};  // in the oriented frame
};

struct CanalExtraction {
  ScanInput input;
  // The oriented volume the steps ran on and the canal's labels in it.
  Volume::Pointer oriented;
  LabelVolume::Pointer canal_mask;       // 1: canal below the entrance, 2: access cavity
  double tilt_deg = 0;                   // the axis from the slice normal
  std::array<double, 3> axis{0, 0, 1};   // in the scan's frame
  bool resampled = false;
  double threshold = 0;
  bool otsu = true;
  double air_mean = 0, dentin_mean = 0;
  double canny_variance_mm2 = 0, canny_lower = 0, canny_upper = 0;
  int entrance_slice = 0, apex_slice = 0;
  double entrance_z_mm = 0;              // in the oriented volume, from its first slice's top
  double apex_depth_mm = 0;              // below the entrance
  std::array<double, 3> origin_P_mm{};   // {P}'s origin in the oriented frame
  std::array<double, 3> origin_P_scan_mm{};  // and in the scan's frame
  std::array<std::array<double, 3>, 3> R_scan_P{};  // {P}'s axes in the scan's frame (columns)
  std::vector<SliceSection> sections;
  double fit_rms_um = 0, fit_max_um = 0, residual_bound_um = 0;
  double contour_offset_um = 0;          // mean (contour radius - area radius)
  double length_mm = 0, volume_mm3 = 0;
  double radius_fit_rms_um = 0;
  std::vector<Void> voids;
  control::CanalModel model;
};

CanalExtraction extractCanal(const ScanInput& scan, const ExtractOptions& options);

// The model file: provenance comments and the model line (control/canal_path.h).
std::string modelFileText(const CanalExtraction& e, const std::string& command);
// The Markdown report.
std::string reportText(const CanalExtraction& e, const std::string& command);

// The centre of the fitted path at depth z (mm) in the scan's frame (mm).
std::array<double, 3> pathPointInScan(const CanalExtraction& e, double z_mm);

// An extraction against a phantom's truth (its scan.txt, sim/micro_ct.h).
struct TruthComparison {
  double true_length_mm = 0, true_volume_mm3 = 0;
  double max_centre_deviation_um = 0;  // the extracted path's largest distance from the true one
  double voxel_um = 0;
};
TruthComparison compareWithTruth(const CanalExtraction& e, const std::string& scan_txt);

// Pictures and the surface (canal_outputs.cpp).
void writeOverlayPng(const CanalExtraction& e, const std::string& path);
void writeMesh(const CanalExtraction& e, const std::string& path);  // .stl, .vtp or .vtk by its name
void renderSurfacePng(const CanalExtraction& e, const std::string& path, int width, int height);

}  // namespace dentibot::canal
