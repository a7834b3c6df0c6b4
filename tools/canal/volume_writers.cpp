// The phantom's DICOM series (ITK's GDCM writer: one file per slice with the
// series' UIDs, positions and spacing) and TIFF stack. ITK only here.
#include "volume_writers.h"

#include <sys/stat.h>

#include <cstdio>
#include <cstring>
#include <vector>

#include <gdcmUIDGenerator.h>
#include <itkGDCMImageIO.h>
#include <itkImage.h>
#include <itkImageFileWriter.h>
#include <itkImageSeriesWriter.h>
#include <itkTIFFImageIO.h>
#include <itkMetaDataObject.h>

#include "canal_errors.h"
#include "report_output.h"

namespace dentibot::canal {

namespace {

using Volume16 = itk::Image<unsigned short, 3>;
using Slice16 = itk::Image<unsigned short, 2>;

void makeFreshDirectory(const std::string& dir) {
  std::string why;
  struct stat st{};
  if (::stat(dir.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) throw OutputError(dir + ": exists and is not a directory");
  }
  if (!tools::makeDirectories(dir, why)) throw OutputError(dir + ": " + why);
}

}  // namespace

void writeDicomSeries(const std::vector<std::uint16_t>& voxels, int nx, int ny, int nz, double voxel_mm, const std::string& dir,
                      std::uint64_t seed) {
  makeFreshDirectory(dir);
  auto volume = Volume16::New();
  Volume16::RegionType region;
  region.SetSize(Volume16::SizeType{{static_cast<Volume16::SizeValueType>(nx), static_cast<Volume16::SizeValueType>(ny),
                                     static_cast<Volume16::SizeValueType>(nz)}});
  volume->SetRegions(region);
  volume->Allocate();
  Volume16::SpacingType sp;
  sp.Fill(voxel_mm);
  volume->SetSpacing(sp);
  if (voxels.size() != region.GetNumberOfPixels()) throw OutputError(dir + ": the scan's size does not match its voxels");
  std::memcpy(volume->GetBufferPointer(), voxels.data(), voxels.size() * sizeof(std::uint16_t));
  const auto size = volume->GetBufferedRegion().GetSize();
  gdcm::UIDGenerator uid;
  const std::string study = uid.Generate(), series = uid.Generate(), frame = uid.Generate();
  std::vector<std::string> files;
  auto io = itk::GDCMImageIO::New();
  io->KeepOriginalUIDOn();
  using Writer = itk::ImageSeriesWriter<Volume16, Slice16>;
  Writer::DictionaryArrayType dictionaries;
  std::vector<itk::MetaDataDictionary> storage(size[2]);
  char buf[256];
  for (std::size_t k = 0; k < size[2]; ++k) {
    std::snprintf(buf, sizeof buf, "%s/slice_%04zu.dcm", dir.c_str(), k);
    struct stat st{};
    if (::lstat(buf, &st) == 0) throw OutputError(std::string(buf) + ": exists; a scan is never written over");
    files.emplace_back(buf);
    itk::MetaDataDictionary& d = storage[k];
    itk::EncapsulateMetaData<std::string>(d, "0008|0060", "CT");
    itk::EncapsulateMetaData<std::string>(d, "0028|0004", "MONOCHROME2");
    itk::EncapsulateMetaData<std::string>(d, "0008|0008", "DERIVED\\SECONDARY");
    itk::EncapsulateMetaData<std::string>(d, "0008|103e", "dentibot-canal phantom (simulated micro-CT)");
    itk::EncapsulateMetaData<std::string>(d, "0010|0010", "PHANTOM^TOOTH");
    itk::EncapsulateMetaData<std::string>(d, "0010|0020", "PHANTOM-" + std::to_string(seed));
    itk::EncapsulateMetaData<std::string>(d, "0020|000d", study);
    itk::EncapsulateMetaData<std::string>(d, "0020|000e", series);
    itk::EncapsulateMetaData<std::string>(d, "0020|0052", frame);
    itk::EncapsulateMetaData<std::string>(d, "0020|0011", "1");
    itk::EncapsulateMetaData<std::string>(d, "0020|0013", std::to_string(k + 1));
    itk::EncapsulateMetaData<std::string>(d, "0008|0018", uid.Generate());
    // The first voxel's centre (sim::ScanGeometry::voxelCentre).
    std::snprintf(buf, sizeof buf, "%.6f\\%.6f\\%.6f", -0.5 * static_cast<double>(size[0] - 1) * voxel_mm,
                  -0.5 * static_cast<double>(size[1] - 1) * voxel_mm, (static_cast<double>(k) + 0.5) * voxel_mm);
    itk::EncapsulateMetaData<std::string>(d, "0020|0032", buf);
    itk::EncapsulateMetaData<std::string>(d, "0020|0037", "1\\0\\0\\0\\1\\0");
    std::snprintf(buf, sizeof buf, "%.6f\\%.6f", voxel_mm, voxel_mm);
    itk::EncapsulateMetaData<std::string>(d, "0028|0030", buf);
    std::snprintf(buf, sizeof buf, "%.6f", voxel_mm);
    itk::EncapsulateMetaData<std::string>(d, "0018|0050", buf);
    itk::EncapsulateMetaData<std::string>(d, "0018|0088", buf);
    dictionaries.push_back(&d);
  }
  auto writer = Writer::New();
  writer->SetInput(volume);
  writer->SetImageIO(io);
  writer->SetFileNames(files);
  writer->SetMetaDataDictionaryArray(&dictionaries);
  try {
    writer->Update();
  } catch (const itk::ExceptionObject& e) {
    throw OutputError(dir + ": the DICOM series could not be written (" + std::string(e.GetDescription()) + ")");
  }
}

void writeTiffStack(const std::vector<std::uint16_t>& voxels, int nx, int ny, int nz, const std::string& dir) {
  makeFreshDirectory(dir);
  const std::size_t per = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  if (voxels.size() != per * static_cast<std::size_t>(nz)) throw OutputError(dir + ": the scan's size does not match its voxels");
  auto slice = Slice16::New();
  Slice16::RegionType region;
  region.SetSize(Slice16::SizeType{{static_cast<Slice16::SizeValueType>(nx), static_cast<Slice16::SizeValueType>(ny)}});
  slice->SetRegions(region);
  slice->Allocate();
  char path[512];
  for (int k = 0; k < nz; ++k) {
    std::snprintf(path, sizeof path, "%s/slice_%04d.tif", dir.c_str(), k);
    struct stat st{};
    if (::lstat(path, &st) == 0) throw OutputError(std::string(path) + ": exists; a scan is never written over");
    std::memcpy(slice->GetBufferPointer(), voxels.data() + static_cast<std::size_t>(k) * per, per * sizeof(std::uint16_t));
    auto writer = itk::ImageFileWriter<Slice16>::New();
    writer->SetImageIO(itk::TIFFImageIO::New());
    writer->SetFileName(path);
    writer->SetInput(slice);
    try {
      writer->Update();
    } catch (const itk::ExceptionObject& e) {
      throw OutputError(std::string(path) + ": could not be written (" + std::string(e.GetDescription()) + ")");
    }
  }
}

}  // namespace dentibot::canal
