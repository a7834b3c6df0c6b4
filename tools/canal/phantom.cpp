// The synthetic micro-CT phantom as files: a DICOM series (dicom_series.h)
// and a 16-bit PNG stack (sim/micro_ct.h).
#include "phantom.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <vector>

#include "volume_writers.h"
#include "report_output.h"

namespace dentibot::canal {

namespace {

void makeFreshDirectory(const std::string& dir) {
  std::string why;
  struct stat st{};
  if (::stat(dir.c_str(), &st) == 0 && !S_ISDIR(st.st_mode)) throw OutputError(dir + ": exists and is not a directory");
  if (!tools::makeDirectories(dir, why)) throw OutputError(dir + ": " + why);
}

}  // namespace

PhantomFiles writePhantom(const sim::ToothPhantom& tooth, const sim::ScannerConfig& scanner, const std::string& dir,
                          const PhantomFormats& formats, const std::function<void(int, int)>& progress) {
  const bool dicom = formats.dicom, png = formats.png, keep = formats.dicom || formats.tiff;
  makeFreshDirectory(dir);
  const sim::ScanGeometry g = sim::scanGeometry(tooth, scanner);
  PhantomFiles out;
  out.geometry = g;
  const std::string scan_txt = dir + "/scan.txt";
  struct stat st{};
  if (::lstat(scan_txt.c_str(), &st) == 0) throw OutputError(scan_txt + ": exists; a scan is never written over");
  std::vector<std::uint16_t> volume;
  const std::string png_dir = dir + "/png";
  if (png) makeFreshDirectory(png_dir);
  std::string error;
  const std::size_t per = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);
  if (keep) volume.resize(per * static_cast<std::size_t>(g.nz));
  const bool ok = sim::scanTooth(
      tooth, scanner,
      [&](int k, const std::vector<std::uint16_t>& values, std::string& err) {
        if (keep) std::memcpy(volume.data() + static_cast<std::size_t>(k) * per, values.data(), per * sizeof(std::uint16_t));
        if (png) {
          char name[32];
          std::snprintf(name, sizeof name, "/slice_%04d.png", k);
          if (!sim::writePng16(png_dir + name, g.nx, g.ny, values, err)) return false;
        }
        if (progress) progress(k + 1, g.nz);
        return true;
      },
      error);
  if (!ok) throw OutputError(error);
  if (dicom) writeDicomSeries(volume, g.nx, g.ny, g.nz, g.voxel * 1e3, dir, scanner.seed);
  if (formats.tiff) writeTiffStack(volume, g.nx, g.ny, g.nz, dir + "/tiff");
  std::string why;
  if (!tools::writeTextFile(scan_txt, sim::scanDescription(tooth, scanner), why)) throw OutputError(scan_txt + ": " + why);
  if (png && !tools::writeTextFile(png_dir + "/scan.txt", sim::scanDescription(tooth, scanner), why)) {
    throw OutputError(png_dir + "/scan.txt: " + why);
  }
  out.slices = g.nz;
  return out;
}

}  // namespace dentibot::canal
