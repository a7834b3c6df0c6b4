#include "canal_pipeline.h"

#include <dirent.h>
#include <sys/stat.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <sstream>

#include <itkAffineTransform.h>
#include <itkBinaryFillholeImageFilter.h>
#include <itkBinaryThresholdImageFilter.h>
#include <itkCannyEdgeDetectionImageFilter.h>
#include <itkConnectedComponentImageFilter.h>
#include <itkExtractImageFilter.h>
#include <itkFlipImageFilter.h>
#include <itkGDCMImageIO.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImageFileReader.h>
#include <itkImageIOFactory.h>
#include <itkImageSeriesReader.h>
#include <itkLinearInterpolateImageFunction.h>
#include <itkMetaDataObject.h>
#include <itkOtsuThresholdImageFilter.h>
#include <itkRelabelComponentImageFilter.h>
#include <itkResampleImageFilter.h>
#include <itkSliceBySliceImageFilter.h>

#include "dentibot/firmware/canal_file.h"

namespace dentibot::canal {

namespace {

using Mask = itk::Image<unsigned char, 3>;
using Slice = itk::Image<float, 2>;
constexpr double kPi = 3.14159265358979323846;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::vector<std::string> listDirectory(const std::string& dir) {
  struct stat st{};
  if (::stat(dir.c_str(), &st) != 0) throw CanalError(dir + ": " + std::strerror(errno));
  if (!S_ISDIR(st.st_mode)) throw CanalError(dir + ": not a directory (give the folder of the slices or the series)");
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) throw CanalError(dir + ": " + std::strerror(errno));
  std::vector<std::string> names;
  while (dirent* e = ::readdir(d)) {
    const std::string n = e->d_name;
    if (n != "." && n != "..") names.push_back(n);
  }
  ::closedir(d);
  std::sort(names.begin(), names.end());
  return names;
}

bool isSliceName(const std::string& name, std::string& kind) {
  const std::string l = lower(name);
  auto ends = [&](const char* ext) {
    const std::size_t n = std::strlen(ext);
    return l.size() > n && l.compare(l.size() - n, n, ext) == 0;
  };
  if (ends(".png")) kind = "PNG";
  else if (ends(".tif") || ends(".tiff")) kind = "TIFF";
  else return false;
  return true;
}

ScanInput readSliceStack(const std::string& dir, const std::vector<std::string>& files, const std::string& kind,
                         const ReadOptions& o) {
  if (!(o.spacing_mm[0] > 0 && o.spacing_mm[1] > 0 && o.spacing_mm[2] > 0)) {
    throw CanalError(dir + ": a stack of " + kind + " slices needs the voxel size: --spacing SX SY SZ (mm)");
  }
  // Every slice a 2-D greyscale image of the first one's size.
  std::size_t w = 0, h = 0;
  for (const std::string& f : files) {
    itk::ImageIOBase::Pointer io = itk::ImageIOFactory::CreateImageIO(f.c_str(), itk::ImageIOFactory::IOFileModeEnum::ReadMode);
    if (!io) throw CanalError(f + ": not a readable " + kind + " image");
    try {
      io->SetFileName(f);
      io->ReadImageInformation();
    } catch (const itk::ExceptionObject& e) {
      throw CanalError(f + ": unreadable (" + std::string(e.GetDescription()) + ")");
    }
    if (io->GetNumberOfDimensions() != 2 && !(io->GetNumberOfDimensions() == 3 && io->GetDimensions(2) == 1)) {
      throw CanalError(f + ": not a 2-D slice");
    }
    if (io->GetNumberOfComponents() != 1) throw CanalError(f + ": not a greyscale slice (" + std::to_string(io->GetNumberOfComponents()) + " channels)");
    if (w == 0) {
      w = io->GetDimensions(0);
      h = io->GetDimensions(1);
    } else if (io->GetDimensions(0) != w || io->GetDimensions(1) != h) {
      throw CanalError(f + ": " + std::to_string(io->GetDimensions(0)) + " x " + std::to_string(io->GetDimensions(1)) +
                       " pixels, the first slice " + std::to_string(w) + " x " + std::to_string(h));
    }
  }
  using Reader = itk::ImageSeriesReader<Volume>;
  auto reader = Reader::New();
  reader->SetFileNames(files);
  try {
    reader->Update();
  } catch (const itk::ExceptionObject& e) {
    throw CanalError(dir + ": the slices could not be read (" + std::string(e.GetDescription()) + ")");
  }
  ScanInput in;
  in.image = reader->GetOutput();
  in.image->DisconnectPipeline();
  Volume::SpacingType sp;
  for (int a = 0; a < 3; ++a) sp[a] = o.spacing_mm[static_cast<std::size_t>(a)];
  in.image->SetSpacing(sp);
  Volume::PointType origin;
  origin.Fill(0.0);
  in.image->SetOrigin(origin);
  Volume::DirectionType dir_id;
  dir_id.SetIdentity();
  in.image->SetDirection(dir_id);
  in.format = kind + " slices";
  in.files = static_cast<int>(files.size());
  in.spacing_mm = o.spacing_mm;
  return in;
}

ScanInput readDicom(const std::string& dir, const ReadOptions& o) {
  auto names = itk::GDCMSeriesFileNames::New();
  names->SetUseSeriesDetails(true);
  names->SetDirectory(dir);
  const auto& uids = names->GetSeriesUIDs();
  if (uids.empty()) throw CanalError(dir + ": no DICOM series and no PNG or TIFF slices in this folder");
  if (uids.size() > 1) {
    std::string list;
    for (const auto& u : uids) list += " " + u;
    throw CanalError(dir + ": " + std::to_string(uids.size()) + " DICOM series in one folder (" + list.substr(1) +
                     "): give each series its own folder");
  }
  const std::vector<std::string> files = names->GetFileNames(uids.front());
  if (files.size() < 2) throw CanalError(dir + ": the DICOM series has " + std::to_string(files.size()) + " slice (a volume needs several)");
  auto io = itk::GDCMImageIO::New();
  auto reader = itk::ImageSeriesReader<Volume>::New();
  reader->SetImageIO(io);
  reader->SetFileNames(files);
  try {
    reader->Update();
  } catch (const itk::ExceptionObject& e) {
    throw CanalError(dir + ": the DICOM series could not be read (" + std::string(e.GetDescription()) + ")");
  }
  ScanInput in;
  in.image = reader->GetOutput();
  in.image->DisconnectPipeline();
  // ITK marks a series whose slice positions are not equally spaced (by
  // any amount: rounding in the positions' text included); beyond 1 % of
  // the spacing a slice is missing or misplaced.
  double deviation = 0.0;
  if (itk::ExposeMetaData<double>(in.image->GetMetaDataDictionary(), "ITK_non_uniform_sampling_deviation", deviation) &&
      deviation > 0.01 * in.image->GetSpacing()[2]) {
    throw CanalError(dir + ": inconsistent slice spacing in the DICOM series (positions deviate by up to " +
                     fmt("%.4f", deviation) + " mm from equal steps: a missing or misplaced slice)");
  }
  if (o.spacing_mm[0] > 0 && o.spacing_mm[1] > 0 && o.spacing_mm[2] > 0) {
    Volume::SpacingType sp;
    for (int a = 0; a < 3; ++a) sp[a] = o.spacing_mm[static_cast<std::size_t>(a)];
    in.image->SetSpacing(sp);
  }
  for (int a = 0; a < 3; ++a) in.spacing_mm[static_cast<std::size_t>(a)] = in.image->GetSpacing()[a];
  in.format = "DICOM";
  in.files = static_cast<int>(files.size());
  in.series_uid = uids.front();
  return in;
}

}  // namespace

ScanInput readScan(const std::string& dir, const ReadOptions& options) {
  const std::vector<std::string> names = listDirectory(dir);
  std::vector<std::string> slices;
  std::string kind;
  for (const std::string& n : names) {
    std::string k;
    if (!isSliceName(n, k)) continue;
    if (!kind.empty() && k != kind) throw CanalError(dir + ": both PNG and TIFF slices in one folder");
    kind = k;
    slices.push_back(dir + "/" + n);
  }
  ScanInput in;
  if (!slices.empty()) {
    if (slices.size() < 2) throw CanalError(dir + ": one slice only (a volume needs several)");
    in = readSliceStack(dir, slices, kind, options);
  } else {
    in = readDicom(dir, options);
  }
  for (double s : in.spacing_mm) {
    if (!(s > 0 && s < 1.0)) throw CanalError(dir + ": voxel size " + fmt("%g", s) + " mm is not a micro-CT's (0-1 mm)");
  }
  if (options.flip) {
    auto flip = itk::FlipImageFilter<Volume>::New();
    itk::FixedArray<bool, 3> axes;
    axes[0] = false;
    axes[1] = false;
    axes[2] = true;
    flip->SetFlipAxes(axes);
    flip->FlipAboutOriginOff();
    flip->SetInput(in.image);
    flip->Update();
    in.image = flip->GetOutput();
    in.image->DisconnectPipeline();
  }
  return in;
}

namespace {

struct Labelled {
  Mask::Pointer material;
  itk::Image<unsigned int, 3>::Pointer labels;  // hollows, by decreasing size
  std::vector<std::size_t> sizes;
  int tooth_top = -1;  // first slice with dentin
};

Labelled labelHollows(const Volume* v, double threshold) {
  auto thr = itk::BinaryThresholdImageFilter<Volume, Mask>::New();
  thr->SetInput(v);
  thr->SetLowerThreshold(static_cast<float>(threshold));
  thr->SetInsideValue(1);
  thr->SetOutsideValue(0);
  thr->Update();
  Labelled out;
  out.material = thr->GetOutput();
  out.material->DisconnectPipeline();
  // The air each slice's dentin encloses.
  using SliceBySlice = itk::SliceBySliceImageFilter<Mask, Mask>;
  auto fill = itk::BinaryFillholeImageFilter<SliceBySlice::InternalInputImageType>::New();
  fill->SetForegroundValue(1);
  fill->SetFullyConnected(false);
  auto sbs = SliceBySlice::New();
  sbs->SetInput(out.material);
  sbs->SetFilter(fill);
  sbs->SetDimension(2);
  sbs->Update();
  Mask::Pointer holes = sbs->GetOutput();
  holes->DisconnectPipeline();
  const std::size_t n = holes->GetBufferedRegion().GetNumberOfPixels();
  unsigned char* h = holes->GetBufferPointer();
  const unsigned char* m = out.material->GetBufferPointer();
  for (std::size_t i = 0; i < n; ++i) h[i] = (h[i] != 0 && m[i] == 0) ? 1 : 0;
  const auto size = v->GetBufferedRegion().GetSize();
  const std::size_t per_slice = size[0] * size[1];
  const std::size_t min_material = std::max<std::size_t>(4, per_slice / 1000);
  for (std::size_t k = 0; k < size[2] && out.tooth_top < 0; ++k) {
    std::size_t c = 0;
    for (std::size_t i = 0; i < per_slice; ++i) c += m[k * per_slice + i];
    if (c >= min_material) out.tooth_top = static_cast<int>(k);
  }
  using Labels = itk::Image<unsigned int, 3>;
  auto cc = itk::ConnectedComponentImageFilter<Mask, Labels>::New();
  cc->SetInput(holes);
  cc->SetFullyConnected(false);
  auto relabel = itk::RelabelComponentImageFilter<Labels, Labels>::New();
  relabel->SetInput(cc->GetOutput());
  relabel->SetMinimumObjectSize(3);
  relabel->Update();
  out.labels = relabel->GetOutput();
  out.labels->DisconnectPipeline();
  for (auto s : relabel->GetSizeOfObjectsInPixels()) out.sizes.push_back(s);
  return out;
}

struct HollowStats {
  int min_k = 1 << 30, max_k = -1;
  bool touches_side = false, touches_last = false;
  bool open = false;  // air around the tooth lies right above some of it (the access opening)
  double sx = 0, sy = 0, sz = 0;  // sums of physical coordinates
  std::size_t count = 0;
};

std::vector<HollowStats> hollowStats(const Volume* v, const Labelled& l) {
  std::vector<HollowStats> st(l.sizes.size() + 1);
  const auto size = v->GetBufferedRegion().GetSize();
  const unsigned int* lab = l.labels->GetBufferPointer();
  const unsigned char* mat = l.material->GetBufferPointer();
  const std::size_t per = size[0] * size[1];
  std::size_t idx = 0;
  for (std::size_t k = 0; k < size[2]; ++k) {
    for (std::size_t j = 0; j < size[1]; ++j) {
      for (std::size_t i = 0; i < size[0]; ++i, ++idx) {
        const unsigned int L = lab[idx];
        if (L == 0 || L >= st.size()) continue;
        HollowStats& s = st[L];
        if (k > 0 && mat[idx - per] == 0 && lab[idx - per] == 0) s.open = true;
        s.min_k = std::min(s.min_k, static_cast<int>(k));
        s.max_k = std::max(s.max_k, static_cast<int>(k));
        if (i == 0 || j == 0 || i + 1 == size[0] || j + 1 == size[1]) s.touches_side = true;
        if (k + 1 == size[2]) s.touches_last = true;
        Volume::IndexType ix{{static_cast<long>(i), static_cast<long>(j), static_cast<long>(k)}};
        Volume::PointType p;
        v->TransformIndexToPhysicalPoint(ix, p);
        s.sx += p[0];
        s.sy += p[1];
        s.sz += p[2];
        ++s.count;
      }
    }
  }
  return st;
}

// The canal: the largest hollow open to the air above the tooth (through
// the access cavity); closed hollows are voids.
unsigned int findCanal(const std::vector<HollowStats>& st, int* voids) {
  unsigned int best = 0;
  for (unsigned int L = 1; L < st.size(); ++L) {
    if (st[L].count == 0 || !st[L].open) continue;
    if (best == 0 || st[L].count > st[best].count) best = L;
  }
  *voids = 0;
  for (unsigned int L = 1; L < st.size(); ++L) {
    if (L != best && st[L].count > 0) ++*voids;
  }
  return best;
}

struct SectionSums {
  std::size_t count = 0;
  double sx = 0, sy = 0;
  int i0 = 1 << 30, i1 = -1, j0 = 1 << 30, j1 = -1;
};

std::vector<SectionSums> sectionSums(const Volume* v, const Labelled& l, unsigned int canal) {
  const auto size = v->GetBufferedRegion().GetSize();
  std::vector<SectionSums> s(size[2]);
  const unsigned int* lab = l.labels->GetBufferPointer();
  const auto sp = v->GetSpacing();
  const auto org = v->GetOrigin();
  std::size_t idx = 0;
  for (std::size_t k = 0; k < size[2]; ++k) {
    for (std::size_t j = 0; j < size[1]; ++j) {
      for (std::size_t i = 0; i < size[0]; ++i, ++idx) {
        if (lab[idx] != canal) continue;
        SectionSums& q = s[k];
        ++q.count;
        q.sx += org[0] + sp[0] * static_cast<double>(i);
        q.sy += org[1] + sp[1] * static_cast<double>(j);
        q.i0 = std::min(q.i0, static_cast<int>(i));
        q.i1 = std::max(q.i1, static_cast<int>(i));
        q.j0 = std::min(q.j0, static_cast<int>(j));
        q.j1 = std::max(q.j1, static_cast<int>(j));
      }
    }
  }
  return s;
}

// The floor of the access cavity. The hollow's section falls from the
// cavity's to the canal's at the largest slice-to-slice drop; a floor cut
// slanted by the slices (a tooth leaning in the scan) spreads the fall over
// several slices, whose half-way level is where the floor meets the canal's
// centre. Returns the first slice below the fall (the canal alone) and the
// floor's position in slice-index units (slice k's centre at k), -1 when
// the section never falls.
struct Entrance {
  int canal_slice = -1;
  double floor_index = 0.0;
};

Entrance findEntrance(const std::vector<SectionSums>& s, int k0, int k1) {
  Entrance out;
  // The fall's middle: the largest drop across a window of W slices.
  constexpr int W = 10;
  int k_mid = -1;
  double best = 0.0;
  const int last = k0 + static_cast<int>(0.6 * (k1 - k0));
  const auto at = [&](int k) { return static_cast<double>(s[static_cast<std::size_t>(std::clamp(k, k0, k1))].count); };
  for (int k = k0 + 1; k <= last; ++k) {
    const double drop = at(k - W / 2) - at(k + W / 2);
    if (drop > best) {
      best = drop;
      k_mid = k;
    }
  }
  if (k_mid < 0 || !(at(k_mid - W) > 1.5 * at(k_mid + W))) return out;
  int k_lo = k_mid;
  while (k_lo + 3 <= k1 && at(k_lo) > 1.05 * at(k_lo + 3)) ++k_lo;
  int k_hi = k_mid - 1;
  while (k_hi - 3 >= k0 && at(k_hi) < 0.95 * at(k_hi - 3)) --k_hi;
  const double level = 0.5 * (at(k_hi) + at(k_lo));
  out.canal_slice = k_lo;
  out.floor_index = k_lo - 0.5;
  for (int k = k_hi + 1; k <= k_lo; ++k) {
    if (at(k) <= level) {
      const double f = (at(k - 1) - level) / std::max(1.0, at(k - 1) - at(k));
      out.floor_index = (k - 1) + f;  // between the centres of k - 1 and k
      break;
    }
  }
  // A floor square to the slices: its fall is within one slice, whose top
  // edge is the floor.
  if (k_lo - k_hi <= 2) out.floor_index = k_lo - 0.5;
  return out;
}

Eigen::Matrix3d rotationTaking(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
}

// Resamples v into a frame whose z axis is `axis` (the scan's frame), about c.
Volume::Pointer resampleAlong(const Volume* v, const Eigen::Vector3d& axis, const Eigen::Vector3d& c, float fill,
                              Eigen::Matrix3d& R_scan_new) {
  R_scan_new = rotationTaking(Eigen::Vector3d::UnitZ(), axis.normalized());
  const auto size = v->GetBufferedRegion().GetSize();
  const auto sp = v->GetSpacing();
  const double step = std::min({sp[0], sp[1], sp[2]});
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (int corner = 0; corner < 8; ++corner) {
    Volume::IndexType ix{{(corner & 1) ? static_cast<long>(size[0]) - 1 : 0, (corner & 2) ? static_cast<long>(size[1]) - 1 : 0,
                          (corner & 4) ? static_cast<long>(size[2]) - 1 : 0}};
    Volume::PointType p;
    v->TransformIndexToPhysicalPoint(ix, p);
    const Eigen::Vector3d q = c + R_scan_new.transpose() * (Eigen::Vector3d(p[0], p[1], p[2]) - c);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  auto transform = itk::AffineTransform<double, 3>::New();
  itk::AffineTransform<double, 3>::MatrixType M;
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) M(r, col) = R_scan_new(r, col);
  transform->SetMatrix(M);
  itk::AffineTransform<double, 3>::InputPointType centre;
  for (int a = 0; a < 3; ++a) centre[a] = c[a];
  transform->SetCenter(centre);
  auto resample = itk::ResampleImageFilter<Volume, Volume>::New();
  resample->SetInput(v);
  resample->SetTransform(transform);
  resample->SetInterpolator(itk::LinearInterpolateImageFunction<Volume, double>::New());
  resample->SetDefaultPixelValue(fill);
  Volume::PointType origin;
  Volume::SizeType out_size;
  Volume::SpacingType out_sp;
  for (int a = 0; a < 3; ++a) {
    origin[a] = lo[a];
    out_size[a] = static_cast<Volume::SizeValueType>(std::ceil((hi[a] - lo[a]) / step)) + 1;
    out_sp[a] = step;
  }
  resample->SetOutputOrigin(origin);
  resample->SetOutputSpacing(out_sp);
  resample->SetSize(out_size);
  Volume::DirectionType d;
  d.SetIdentity();
  resample->SetOutputDirection(d);
  resample->Update();
  Volume::Pointer out = resample->GetOutput();
  out->DisconnectPipeline();
  return out;
}

double polyValue(const std::array<double, 7>& c, double z) {
  double v = 0.0;
  for (double a : c) v = v * z + a;
  return v;
}
double polySlope(const std::array<double, 7>& c, double z) {
  double v = 0.0;
  for (int p = 0; p < 6; ++p) v = v * z + c[static_cast<std::size_t>(p)] * (6 - p);
  return v;
}

// Least-squares sixth-order polynomial through (z, value), coefficients of
// z^6 .. z^0 (z in mm), fitted in z / z_max for its conditioning.
std::array<double, 7> fitSixthOrder(const std::vector<double>& z, const std::vector<double>& value) {
  const double zmax = *std::max_element(z.begin(), z.end());
  Eigen::MatrixXd A(static_cast<Eigen::Index>(z.size()), 7);
  Eigen::VectorXd b(static_cast<Eigen::Index>(z.size()));
  for (std::size_t r = 0; r < z.size(); ++r) {
    const double t = z[r] / zmax;
    double tp = 1.0;
    for (int p = 0; p <= 6; ++p) {
      A(static_cast<Eigen::Index>(r), p) = tp;
      tp *= t;
    }
    b(static_cast<Eigen::Index>(r)) = value[r];
  }
  const Eigen::VectorXd a = A.colPivHouseholderQr().solve(b);
  std::array<double, 7> c{};
  for (int p = 0; p <= 6; ++p) c[static_cast<std::size_t>(6 - p)] = a(p) / std::pow(zmax, p);
  return c;
}

}  // namespace

std::array<double, 3> pathPointInScan(const CanalExtraction& e, double z_mm) {
  const Eigen::Vector3d pP(polyValue(e.model.g, z_mm), polyValue(e.model.h, z_mm), z_mm);
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = e.R_scan_P[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
  const Eigen::Vector3d o(e.origin_P_scan_mm[0], e.origin_P_scan_mm[1], e.origin_P_scan_mm[2]);
  const Eigen::Vector3d p = o + R * pP;
  return {p.x(), p.y(), p.z()};
}

CanalExtraction extractCanal(const ScanInput& scan, const ExtractOptions& o) {
  CanalExtraction e;
  e.input = scan;
  const Volume* v = scan.image.GetPointer();
  try {
    // Threshold: Otsu's level unless given.
    if (std::isnan(o.threshold)) {
      auto otsu = itk::OtsuThresholdImageFilter<Volume, Mask>::New();
      otsu->SetInput(v);
      otsu->SetNumberOfHistogramBins(256);
      otsu->Update();
      e.threshold = otsu->GetThreshold();
      e.otsu = true;
    } else {
      e.threshold = o.threshold;
      e.otsu = false;
    }
    {
      double sa = 0, sd = 0;
      std::size_t na = 0, nd = 0;
      const float* px = v->GetBufferPointer();
      const std::size_t n = v->GetBufferedRegion().GetNumberOfPixels();
      for (std::size_t i = 0; i < n; ++i) {
        const double x = px[i];
        if (x > e.threshold) {
          sd += x;
          ++nd;
        } else {
          sa += x;
          ++na;
        }
      }
      if (na == 0 || nd == 0) throw CanalError("the threshold " + fmt("%g", e.threshold) + " leaves no " + (nd == 0 ? "dentin" : "air") + " in the volume");
      e.air_mean = sa / static_cast<double>(na);
      e.dentin_mean = sd / static_cast<double>(nd);
    }
    Labelled lab = labelHollows(v, e.threshold);
    if (lab.tooth_top < 0) throw CanalError("no tooth in the volume: no slice has dentin above the threshold " + fmt("%g", e.threshold));
    std::vector<HollowStats> st = hollowStats(v, lab);
    int voids = 0;
    unsigned int canal = findCanal(st, &voids);
    if (canal == 0) {
      throw CanalError("no canal found: no hollow inside the tooth reaches its top face through an access cavity (" +
                       std::to_string(voids) + " closed voids; is the opening towards the last slice? --flip)");
    }
    // The scan must hold the whole canal (checked as scanned: a resampled
    // volume's corners are filled with air).
    if (st[canal].touches_side) throw CanalError("the canal reaches the side of the volume: the scan does not hold the whole canal (its path leaves the volume)");
    if (st[canal].touches_last) throw CanalError("the canal reaches the last slice: the scan ends before the apex (its path leaves the volume; --flip if the opening is there)");
    // The axis: given, the slices as scanned, or the canal's principal axis
    // below the entrance.
    Eigen::Vector3d axis(o.axis[0], o.axis[1], o.axis[2]);
    Volume::Pointer work = scan.image;
    Eigen::Matrix3d R_scan_work = Eigen::Matrix3d::Identity();
    Eigen::Vector3d resample_centre = Eigen::Vector3d::Zero();
    {
      std::vector<SectionSums> sec = sectionSums(v, lab, canal);
      const int k_e = std::isnan(o.entrance_depth_mm)
                          ? findEntrance(sec, st[canal].min_k, st[canal].max_k).canal_slice
                          : lab.tooth_top + static_cast<int>(std::lround(o.entrance_depth_mm / v->GetSpacing()[2]));
      if (k_e < 0) throw CanalError("no access-cavity floor found: the hollow's section never narrows from the cavity to the canal (give --entrance-mm)");
      if (o.use_volume_axis) {
        axis = Eigen::Vector3d::UnitZ();
      } else if (axis.norm() == 0.0) {
        // Principal axis of the canal's section centroids (one point per
        // slice, so that wide slices do not weigh more).
        std::vector<Eigen::Vector3d> pts;
        for (int k = k_e; k <= st[canal].max_k; ++k) {
          const SectionSums& q = sec[static_cast<std::size_t>(k)];
          if (q.count == 0) continue;
          Volume::IndexType ix{{0, 0, k}};
          Volume::PointType p;
          v->TransformIndexToPhysicalPoint(ix, p);
          pts.emplace_back(q.sx / static_cast<double>(q.count), q.sy / static_cast<double>(q.count), p[2]);
        }
        if (pts.size() < 10) throw CanalError("the canal below the entrance spans " + std::to_string(pts.size()) + " slices: too short to find its axis");
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const auto& p : pts) mean += p;
        mean /= static_cast<double>(pts.size());
        Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
        for (const auto& p : pts) C += (p - mean) * (p - mean).transpose();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
        axis = es.eigenvectors().col(2);
      }
      axis.normalize();
      if (axis.z() < 0) axis = -axis;
      e.tilt_deg = std::acos(std::clamp(axis.z(), -1.0, 1.0)) * 180.0 / kPi;
      for (int a = 0; a < 3; ++a) e.axis[static_cast<std::size_t>(a)] = axis[a];
      if (e.tilt_deg > kResampleAboveDeg) {
        const SectionSums& q = sec[static_cast<std::size_t>(k_e)];
        Volume::IndexType ix{{0, 0, k_e}};
        Volume::PointType p;
        v->TransformIndexToPhysicalPoint(ix, p);
        const Eigen::Vector3d c(q.sx / static_cast<double>(std::max<std::size_t>(1, q.count)),
                                q.sy / static_cast<double>(std::max<std::size_t>(1, q.count)), p[2]);
        work = resampleAlong(v, axis, c, static_cast<float>(e.air_mean), R_scan_work);
        resample_centre = c;
        e.resampled = true;
        lab = labelHollows(work, e.threshold);
        if (lab.tooth_top < 0) throw CanalError("no tooth left after orienting the volume along the axis");
        st = hollowStats(work, lab);
        canal = findCanal(st, &voids);
        if (canal == 0) throw CanalError("no canal open to the top face after orienting the volume along the axis");
      }
    }
    const Volume* w = work.GetPointer();
    e.oriented = work;
    const auto size = w->GetBufferedRegion().GetSize();
    const auto sp = w->GetSpacing();
    const HollowStats& cs = st[canal];
    std::vector<SectionSums> sec = sectionSums(w, lab, canal);
    Entrance ent;
    if (std::isnan(o.entrance_depth_mm)) {
      ent = findEntrance(sec, cs.min_k, cs.max_k);
    } else {
      ent.floor_index = lab.tooth_top - 0.5 + o.entrance_depth_mm / sp[2];
      ent.canal_slice = static_cast<int>(std::ceil(ent.floor_index + 0.5));
    }
    const int k_e = ent.canal_slice;
    if (k_e < 0 || k_e >= cs.max_k) throw CanalError("no access-cavity floor found: the hollow's section never narrows from the cavity to the canal (give --entrance-mm)");
    int k_a = cs.max_k;
    while (k_a > k_e && sec[static_cast<std::size_t>(k_a)].count < 3) --k_a;
    if (k_a - k_e < 10) throw CanalError("the canal below the entrance spans " + std::to_string(k_a - k_e + 1) + " slices: too short for a model");
    e.entrance_slice = k_e;
    e.apex_slice = k_a;
    Volume::PointType p0;
    w->TransformIndexToPhysicalPoint(Volume::IndexType{{0, 0, k_e}}, p0);
    const double z_entrance = p0[2] - sp[2] * (k_e - ent.floor_index);  // the floor where it meets the canal
    const double band = p0[2] - 0.5 * sp[2] - z_entrance;  // floor to the first slice of the canal alone
    e.entrance_z_mm = z_entrance;
    const double pixel_area = sp[0] * sp[1];
    // A full section near the apex: the apex lies where the fading sections
    // (the end, cut slanted) add up to whole slices of it.
    const int k_ref = std::max(k_e, k_a - 5);
    const double a_ref = static_cast<double>(sec[static_cast<std::size_t>(k_ref)].count);
    double fade = 0.0;
    for (int k = k_ref + 1; k <= k_a; ++k) fade += std::min(1.0, static_cast<double>(sec[static_cast<std::size_t>(k)].count) / a_ref);
    e.apex_depth_mm = (k_ref - k_e + 1 + fade) * sp[2] + band;
    // Masks for the mesh and the pictures.
    e.canal_mask = LabelVolume::New();
    e.canal_mask->CopyInformation(work);
    e.canal_mask->SetRegions(w->GetBufferedRegion());
    e.canal_mask->Allocate();
    e.canal_mask->FillBuffer(0);
    {
      const unsigned int* L = lab.labels->GetBufferPointer();
      unsigned short* M = e.canal_mask->GetBufferPointer();
      const std::size_t per = size[0] * size[1];
      for (std::size_t k = 0; k < size[2]; ++k)
        for (std::size_t i = 0; i < per; ++i)
          if (L[k * per + i] == canal) M[k * per + i] = static_cast<int>(k) >= k_e ? 1 : 2;
    }
    // Per slice: the section and Canny's contour of its wall.
    const double sigma_px = 1.0;
    const double step_height = e.dentin_mean - e.air_mean;
    const double blur = std::sqrt(sigma_px * sigma_px + 1.0 / 12.0);
    const double g_max = step_height / (blur * std::sqrt(2.0 * kPi));  // per pixel
    e.canny_variance_mm2 = sigma_px * sigma_px * sp[0] * sp[0];
    e.canny_upper = 0.5 * g_max;
    e.canny_lower = 0.25 * g_max;
    const unsigned short* M = e.canal_mask->GetBufferPointer();
    for (int k = k_e; k <= k_a; ++k) {
      const SectionSums& q = sec[static_cast<std::size_t>(k)];
      if (q.count == 0) continue;
      SliceSection s;
      s.slice = k;
      Volume::PointType pk;
      w->TransformIndexToPhysicalPoint(Volume::IndexType{{0, 0, k}}, pk);
      s.z_mm = pk[2] - z_entrance;
      s.area_mm2 = static_cast<double>(q.count) * pixel_area;
      s.cx_mm = q.sx / static_cast<double>(q.count);
      s.cy_mm = q.sy / static_cast<double>(q.count);
      const int margin = 6;
      const long i0 = std::max(0, q.i0 - margin), j0 = std::max(0, q.j0 - margin);
      const long i1 = std::min(static_cast<long>(size[0]) - 1, static_cast<long>(q.i1 + margin));
      const long j1 = std::min(static_cast<long>(size[1]) - 1, static_cast<long>(q.j1 + margin));
      auto extract = itk::ExtractImageFilter<Volume, Slice>::New();
      extract->SetInput(work);
      Volume::RegionType roi;
      roi.SetIndex(Volume::IndexType{{i0, j0, k}});
      roi.SetSize(Volume::SizeType{{static_cast<Volume::SizeValueType>(i1 - i0 + 1), static_cast<Volume::SizeValueType>(j1 - j0 + 1), 0}});
      extract->SetExtractionRegion(roi);
      extract->SetDirectionCollapseToSubmatrix();
      extract->Update();
      Slice::Pointer plane = extract->GetOutput();
      plane->DisconnectPipeline();
      // In pixel units: Canny's variance and thresholds per pixel.
      Slice::SpacingType one;
      one.Fill(1.0);
      plane->SetSpacing(one);
      auto canny = itk::CannyEdgeDetectionImageFilter<Slice, Slice>::New();
      canny->SetInput(plane);
      canny->SetVariance(sigma_px * sigma_px);
      canny->SetMaximumError(0.01f);
      canny->SetUpperThreshold(static_cast<float>(e.canny_upper));
      canny->SetLowerThreshold(static_cast<float>(e.canny_lower));
      canny->Update();
      const Slice* edges = canny->GetOutput();
      const long W = i1 - i0 + 1, H = j1 - j0 + 1;
      const float* ed = edges->GetBufferPointer();
      double rsum = 0.0;
      const double cxi = (s.cx_mm - w->GetOrigin()[0]) / sp[0], cyj = (s.cy_mm - w->GetOrigin()[1]) / sp[1];
      for (long jj = 0; jj < H; ++jj) {
        for (long ii = 0; ii < W; ++ii) {
          if (!(ed[jj * W + ii] > 0.0f)) continue;
          // The wall's edge: within two pixels of the canal's section.
          bool near = false;
          for (long dj = -2; dj <= 2 && !near; ++dj) {
            for (long di = -2; di <= 2 && !near; ++di) {
              const long gi = i0 + ii + di, gj = j0 + jj + dj;
              if (gi < 0 || gj < 0 || gi >= static_cast<long>(size[0]) || gj >= static_cast<long>(size[1])) continue;
              near = M[(static_cast<std::size_t>(k) * size[1] + static_cast<std::size_t>(gj)) * size[0] + static_cast<std::size_t>(gi)] == 1;
            }
          }
          if (!near) continue;
          const int gi = static_cast<int>(i0 + ii), gj = static_cast<int>(j0 + jj);
          s.contour.push_back({gi, gj});
          rsum += std::hypot((gi - cxi) * sp[0], (gj - cyj) * sp[1]);
        }
      }
      s.contour_points = static_cast<int>(s.contour.size());
      s.contour_radius_mm = s.contour_points > 0 ? rsum / s.contour_points : 0.0;
      e.sections.push_back(std::move(s));
    }
    // The path: sixth-order polynomials through the centroids of the whole
    // sections (the slanted end's partial ones, below k_ref, left out: their
    // centroids lie off the path by up to the apex radius).
    const auto whole = [&](const SliceSection& s) { return s.slice <= k_ref && s.area_mm2 >= 0.25 * a_ref * pixel_area; };
    std::vector<double> zs, xs, ys;
    for (const SliceSection& s : e.sections) {
      if (!whole(s)) continue;
      zs.push_back(s.z_mm);
      xs.push_back(s.cx_mm);
      ys.push_back(s.cy_mm);
    }
    if (zs.size() < 10) throw CanalError("too few whole sections of the canal (" + std::to_string(zs.size()) + ") for the path fit");
    std::array<double, 7> gx = fitSixthOrder(zs, xs), gy = fitSixthOrder(zs, ys);
    e.residual_bound_um = o.max_residual_um > 0 ? o.max_residual_um : 3.0 * sp[0] * 1e3;
    double ss = 0.0, worst = 0.0, worst_z = 0.0;
    std::size_t n_fit = 0;
    for (SliceSection& s : e.sections) {
      s.fit_dx_um = (s.cx_mm - polyValue(gx, s.z_mm)) * 1e3;
      s.fit_dy_um = (s.cy_mm - polyValue(gy, s.z_mm)) * 1e3;
      if (!whole(s)) continue;
      const double r2 = s.fit_dx_um * s.fit_dx_um + s.fit_dy_um * s.fit_dy_um;
      ss += r2;
      ++n_fit;
      if (std::sqrt(r2) > worst) {
        worst = std::sqrt(r2);
        worst_z = s.z_mm;
      }
    }
    e.fit_rms_um = std::sqrt(ss / static_cast<double>(n_fit));
    e.fit_max_um = worst;
    if (worst > e.residual_bound_um) {
      throw CanalError("the path fit's largest residual, " + fmt("%.1f", worst) + " um at " + fmt("%.2f", worst_z) +
                       " mm below the entrance, exceeds the bound " + fmt("%.1f", e.residual_bound_um) +
                       " um (--max-residual-um): the canal is not one smooth path along the axis");
    }
    // {P}: origin on the path at the entrance, axes of the oriented volume.
    const double x0 = polyValue(gx, 0.0), y0 = polyValue(gy, 0.0);
    gx[6] -= x0;
    gy[6] -= y0;
    e.origin_P_mm = {x0, y0, z_entrance};
    // Arc length and the radius profile.
    e.model = control::CanalModel{};
    std::snprintf(e.model.name, sizeof e.model.name, "%s", o.name.c_str());
    e.model.g = gx;
    e.model.h = gy;
    const auto arc = [&](double z1) {
      constexpr int kSteps = 2000;
      double L = 0.0;
      for (int i = 0; i < kSteps; ++i) {
        const double za = z1 * i / kSteps, zb = z1 * (i + 1) / kSteps;
        L += std::hypot(polyValue(gx, zb) - polyValue(gx, za), polyValue(gy, zb) - polyValue(gy, za), zb - za);
      }
      return L;
    };
    e.length_mm = arc(e.apex_depth_mm);
    // Between the floor and the first slice of the canal alone, the canal's
    // section is that slice's.
    double vol = band * e.sections.front().area_mm2;
    std::vector<double> ss_arc, rr;
    double offset_sum = 0.0;
    int offset_n = 0;
    for (SliceSection& s : e.sections) {
      vol += s.area_mm2 * sp[2];
      const double slope2 = std::pow(polySlope(gx, s.z_mm), 2) + std::pow(polySlope(gy, s.z_mm), 2);
      const double cos_t = 1.0 / std::sqrt(1.0 + slope2);
      s.radius_mm = std::sqrt(s.area_mm2 * cos_t / kPi);
      if (!whole(s)) continue;
      ss_arc.push_back(arc(std::max(0.0, s.z_mm)));
      rr.push_back(s.radius_mm);
      if (s.contour_points >= 8) {
        offset_sum += s.contour_radius_mm - s.radius_mm;
        ++offset_n;
      }
    }
    e.volume_mm3 = vol;
    e.contour_offset_um = offset_n > 0 ? 1e3 * offset_sum / offset_n : 0.0;
    {
      // r(s) = r_apex + d (1 - s/L)^p (control/canal_path.h): for each p of
      // a grid, linear least squares in (r_apex, d); the p of the smallest
      // residual, refined once on a finer grid about it.
      const double n = static_cast<double>(rr.size());
      const double L = e.length_mm;
      struct Fit {
        double p = 1, r_apex = 0, d = 0, sres = -1;
      };
      const auto weight = [&](std::size_t i, double p) { return std::pow(std::max(0.0, 1.0 - ss_arc[i] / L), p); };
      const auto fitAt = [&](double p) {
        double sw = 0, sww = 0, sr = 0, swr = 0;
        for (std::size_t i = 0; i < rr.size(); ++i) {
          const double wt = weight(i, p);
          sw += wt;
          sww += wt * wt;
          sr += rr[i];
          swr += wt * rr[i];
        }
        Fit f;
        f.p = p;
        const double det = n * sww - sw * sw;
        f.d = det > 0 ? (n * swr - sw * sr) / det : 0.0;
        f.r_apex = (sr - f.d * sw) / n;
        f.sres = 0;
        for (std::size_t i = 0; i < rr.size(); ++i) f.sres += std::pow(rr[i] - (f.r_apex + f.d * weight(i, p)), 2);
        return f;
      };
      Fit best;
      for (int k = 0; k <= 50; ++k) {  // p in [1, 6], then +-0.1 about the best in 0.005
        const Fit f = fitAt(1.0 + 0.1 * k);
        if (best.sres < 0 || f.sres < best.sres) best = f;
      }
      const double p_coarse = best.p;
      for (int k = -20; k <= 20; ++k) {
        const double p = p_coarse + 0.005 * k;
        if (p < 1.0 || p > 6.0) continue;
        const Fit f = fitAt(p);
        if (f.sres < best.sres) best = f;
      }
      e.radius_fit_rms_um = 1e3 * std::sqrt(best.sres / n);
      double r_apex = best.r_apex, r_entr = best.r_apex + best.d;
      double mr = 0;
      for (double r : rr) mr += r;
      mr /= n;
      if (r_apex > r_entr) {  // not narrowing: one radius
        r_entr = r_apex = mr;
        best.p = 1.0;
      }
      const double r_min = *std::min_element(rr.begin(), rr.end());
      if (!(r_apex > 0)) r_apex = r_min;
      e.model.entrance_radius_mm = r_entr;
      e.model.apex_radius_mm = r_apex;
      e.model.radius_exponent = best.p;
    }
    e.model.length_mm = e.length_mm;
    char why[256];
    if (!firmware::checkCanalModel(e.model, why, sizeof why)) {
      throw CanalError(std::string("the extracted model would not load: ") + why);
    }
    // {P} in the scan's frame: p_scan = R (q - c) + c for a point q of the
    // oriented volume (R, c: identity and 0 without resampling).
    const Eigen::Vector3d o_scan = R_scan_work * (Eigen::Vector3d(x0, y0, z_entrance) - resample_centre) + resample_centre;
    for (int r = 0; r < 3; ++r) {
      e.origin_P_scan_mm[static_cast<std::size_t>(r)] = o_scan[r];
      for (int c = 0; c < 3; ++c) e.R_scan_P[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)] = R_scan_work(r, c);
    }
    // Voids: the hollows other than the canal.
    for (unsigned int L = 1; L < st.size(); ++L) {
      if (L == canal || st[L].count == 0) continue;
      Void vd;
      vd.voxels = static_cast<int>(st[L].count);
      vd.volume_mm3 = static_cast<double>(st[L].count) * pixel_area * sp[2];
      vd.centre_mm = {st[L].sx / static_cast<double>(st[L].count), st[L].sy / static_cast<double>(st[L].count),
                      st[L].sz / static_cast<double>(st[L].count)};
      e.voids.push_back(vd);
    }
  } catch (const itk::ExceptionObject& ex) {
    throw CanalError(std::string("image processing failed: ") + ex.GetDescription());
  }
  return e;
}

}  // namespace dentibot::canal
