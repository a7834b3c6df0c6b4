// dentibot-canal phantom: a simulated micro-CT of a tooth with a known canal
// (sim/micro_ct.h) written as the pipeline reads it.
//   DIR/slice_NNNN.dcm   the DICOM series (spacing and positions inside)
//   DIR/png/             the same slices as a 16-bit PNG stack (give --spacing)
//   DIR/tiff/            and as 16-bit TIFF slices, when asked for
//   DIR/scan.txt         the truth: geometry, the canal model, length, volume
#pragma once

#include <functional>
#include <string>

#include "canal_pipeline.h"
#include "dentibot/sim/micro_ct.h"

namespace dentibot::canal {

struct PhantomFiles {
  sim::ScanGeometry geometry;
  int slices = 0;
};

// Throws OutputError when a file exists or cannot be written.
struct PhantomFormats {
  bool dicom = true, png = true, tiff = false;
};

PhantomFiles writePhantom(const sim::ToothPhantom& tooth, const sim::ScannerConfig& scanner, const std::string& dir,
                          const PhantomFormats& formats, const std::function<void(int done, int total)>& progress);

}  // namespace dentibot::canal
