// The phantom's volume as files, through ITK's writers (this file and its
// .cpp include ITK only: ITK's own copy of Eigen must not meet the
// controller's).
//
// Writes a 16-bit volume as a DICOM CT series (ITK's GDCM writer): DIR/slice_NNNN.dcm, one per
// slice, sharing the study, series and frame-of-reference UIDs, each with its position, the
// pixel spacing and the slice spacing. DIR is created; an existing slice is never written over
// (OutputError). voxels: x fastest, then y, then z; slice k's first voxel centre at
// (-(nx-1)/2, -(ny-1)/2, k + 1/2) voxels (sim::ScanGeometry::voxelCentre).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace dentibot::canal {

void writeDicomSeries(const std::vector<std::uint16_t>& voxels, int nx, int ny, int nz, double voxel_mm, const std::string& dir,
                      std::uint64_t seed);
// The same volume as 16-bit TIFF slices DIR/slice_NNNN.tif (ITK's TIFF writer; the voxel size is
// not in them: give --spacing).
void writeTiffStack(const std::vector<std::uint16_t>& voxels, int nx, int ny, int nz, const std::string& dir);

}  // namespace dentibot::canal
