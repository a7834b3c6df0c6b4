#include "dentibot/sim/micro_ct.h"

#include <fcntl.h>
#include <png.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "dentibot/sim/xorshift.h"

namespace dentibot::sim {

using control::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;

double maxRadius(const ToothPhantom& t) {
  double r = 0.0;
  const double apex = t.canal.apexDepth();
  for (int i = 0; i <= 200; ++i) r = std::max(r, t.radiusAtDepth(apex * i / 200.0));
  return r;
}

// The dentin the tooth needs around its axis to hold the canal with the margin.
double neededRadius(const ToothPhantom& t) {
  const double apex = t.canal.apexDepth();
  double need = t.access_radius + t.dentin_margin;
  for (int i = 0; i <= 400; ++i) {
    const double z = apex * i / 400.0;
    const Vec3 c = t.canal.centre(z);
    need = std::max(need, std::hypot(c.x(), c.y()) + t.radiusAtDepth(z) + t.dentin_margin);
  }
  return need;
}

struct ToothShape {
  double top_z, entrance_z, bottom_z, radius_top, radius_bottom;
  double radiusAt(double z) const {
    const double f = std::clamp((z - top_z) / (bottom_z - top_z), 0.0, 1.0);
    return radius_top + (radius_bottom - radius_top) * f;
  }
};

ToothShape toothShape(const ToothPhantom& t) {
  ToothShape s{};
  s.top_z = t.air_above;
  s.entrance_z = s.top_z + t.crown_height;
  s.bottom_z = s.entrance_z + t.canal.apexDepth() + t.root_beyond_apex;
  const double need = neededRadius(t);
  s.radius_top = std::max(t.top_radius, need);
  s.radius_bottom = need;
  return s;
}

// The void's centre in {P}: beside the path at its depth, across the wall.
Vec3 voidCentre(const ToothPhantom& t) {
  const double z = t.void_depth_fraction * t.canal.apexDepth();
  const Vec3 c = t.canal.centre(z);
  const Vec3 tan = t.canal.tangent(z);
  Vec3 side = tan.cross(Vec3::UnitX());
  side.normalize();
  return c + side * (t.radiusAtDepth(z) + t.void_radius + t.void_offset);
}

}  // namespace

double ToothPhantom::radiusAtDepth(double z) const {
  if (radius_samples.empty()) return canal.radiusAtDepth(z);
  const double apex = canal.apexDepth();
  const int n = static_cast<int>(radius_samples.size());
  if (n == 1 || !(apex > 0)) return radius_samples.front();
  const double u = std::clamp(z / apex, 0.0, 1.0) * (n - 1);
  const int i = std::min(n - 2, static_cast<int>(u));
  const double f = u - i;
  return radius_samples[static_cast<std::size_t>(i)] * (1 - f) + radius_samples[static_cast<std::size_t>(i + 1)] * f;
}

void ToothPhantom::fitAccessCavity() {
  double r = 0.0;
  for (int i = 0; i <= 50; ++i) r = std::max(r, radiusAtDepth(std::min(1e-3, canal.apexDepth()) * i / 50.0));
  access_radius = std::max(access_radius, 1.6 * r);
}

Vec3 ScanGeometry::voxelCentre(int i, int j, int k) const {
  return Vec3((i - 0.5 * (nx - 1)) * voxel, (j - 0.5 * (ny - 1)) * voxel, (k + 0.5) * voxel);
}

Vec3 ScanGeometry::toScan(const Vec3& q) const {
  const double c = std::cos(tilt), s = std::sin(tilt);
  const Vec3 d = q - entrance_V;
  return entrance_V + Vec3(d.x(), c * d.y() - s * d.z(), s * d.y() + c * d.z());
}

Vec3 ScanGeometry::toTooth(const Vec3& p) const {
  const double c = std::cos(tilt), s = std::sin(tilt);
  const Vec3 d = p - entrance_V;
  return entrance_V + Vec3(d.x(), c * d.y() + s * d.z(), -s * d.y() + c * d.z());
}

Vec3 ScanGeometry::pathInScan(const control::CanalModel& canal, double z) const {
  return toScan(entrance_V + canal.centre(z));
}

ScanGeometry scanGeometry(const ToothPhantom& tooth, const ScannerConfig& scanner) {
  const ToothShape s = toothShape(tooth);
  ScanGeometry g;
  g.voxel = scanner.voxel;
  g.tilt = scanner.tilt;
  const double half = std::max(s.radius_top, s.radius_bottom) + 0.1e-3;
  const double lean = std::abs(std::sin(scanner.tilt));
  const double height = s.bottom_z - s.top_z;
  g.nx = static_cast<int>(std::ceil(2.0 * half / scanner.voxel));
  // Tilted, the tooth sweeps sideways in y and its ends rise and sink in z.
  g.ny = static_cast<int>(std::ceil((2.0 * half + 2.0 * lean * std::max(height, s.entrance_z)) / scanner.voxel));
  g.nz = static_cast<int>(std::ceil((s.bottom_z + 0.1e-3 + 2.0 * lean * half) / scanner.voxel));
  g.entrance_V = Vec3(0.0, 0.0, s.entrance_z + lean * half);
  g.top_face_z = s.top_z;
  g.tooth_bottom_z = s.bottom_z;
  g.apex_depth = tooth.canal.apexDepth();
  return g;
}

double trueCanalVolume(const ToothPhantom& tooth) {
  // Cross-sections perpendicular to the path: dV = pi r^2 ds.
  const double apex = tooth.canal.apexDepth();
  constexpr int kSteps = 4000;
  double v = 0.0;
  for (int i = 0; i < kSteps; ++i) {
    const double z0 = apex * i / kSteps, z1 = apex * (i + 1) / kSteps, zm = 0.5 * (z0 + z1);
    const double ds = (tooth.canal.centre(z1) - tooth.canal.centre(z0)).norm();
    const double r = tooth.radiusAtDepth(zm);
    v += kPi * r * r * ds;
  }
  return v;
}

bool scanTooth(const ToothPhantom& tooth, const ScannerConfig& scanner, const SliceSink& slice, std::string& error) {
  if (!(scanner.voxel >= 1e-6 && scanner.voxel <= 100e-6)) {
    error = "the voxel size must be 1-100 um";
    return false;
  }
  const double apex = tooth.canal.apexDepth();
  if (!(apex > 0)) {
    error = "the canal model has no length";
    return false;
  }
  const ScanGeometry g = scanGeometry(tooth, scanner);
  const ToothShape s = toothShape(tooth);
  const double vox = scanner.voxel;
  const double r_max = maxRadius(tooth);
  const Vec3 void_P = voidCentre(tooth);
  const Vec3 apex_c = tooth.canal.centre(apex), apex_t = tooth.canal.tangent(apex);
  // Path samples every quarter voxel with their radii.
  const double h = 0.25 * vox;
  const int n_path = static_cast<int>(std::ceil(apex / h)) + 1;
  std::vector<Vec3> path(static_cast<std::size_t>(n_path));
  std::vector<double> radius(static_cast<std::size_t>(n_path));
  for (int m = 0; m < n_path; ++m) {
    const double z = std::min(apex, m * h);
    path[static_cast<std::size_t>(m)] = tooth.canal.centre(z);
    radius[static_cast<std::size_t>(m)] = tooth.radiusAtDepth(z);
  }
  const double window = r_max + 3.0 * vox;
  Xorshift64Star rng(scanner.seed * 0x9E3779B97F4A7C15ULL + 1);
  std::vector<std::uint16_t> values(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny));
  for (int k = 0; k < g.nz; ++k) {
    // Tooth coordinates are shifted by the scan's margin (entrance_V - the
    // untilted entrance) so that the tooth's shape functions apply.
    const Vec3 shift(0.0, 0.0, g.entrance_V.z() - s.entrance_z);
    for (int j = 0; j < g.ny; ++j) {
      // Per row: the depth range of the row's points in the tooth frame.
      const Vec3 row_a = g.toTooth(g.voxelCentre(0, j, k)) - shift, row_b = g.toTooth(g.voxelCentre(g.nx - 1, j, k)) - shift;
      const double zP_row = 0.5 * (row_a.z() + row_b.z()) - s.entrance_z;
      const int m0 = std::clamp(static_cast<int>(std::floor((zP_row - window) / h)), 0, n_path - 1);
      const int m1 = std::clamp(static_cast<int>(std::ceil((zP_row + window) / h)), 0, n_path - 1);
      const bool near_canal = zP_row > -window && zP_row < apex + window;
      const Vec3 c_here = tooth.canal.centre(std::clamp(zP_row, 0.0, apex));
      for (int i = 0; i < g.nx; ++i) {
        const Vec3 pV = g.toTooth(g.voxelCentre(i, j, k)) - shift;  // in the untilted tooth's frame
        const double zV = pV.z();
        const double R = s.radiusAt(zV);
        const Vec3 pP = pV - Vec3(0.0, 0.0, s.entrance_z);
        const double rho = std::hypot(pV.x(), pV.y());
        // Signed distances (m, positive outside).
        const double d_tooth = std::max({rho - R, s.top_z - zV, zV - s.bottom_z});
        const double d_access = tooth.access_radius > 0 ? std::max({rho - tooth.access_radius, zV - s.entrance_z, s.top_z - 1e-3 - zV}) : 1.0;
        double d_canal = 1.0;
        if (near_canal && std::abs(pP.x() - c_here.x()) < 2.0 * window && std::abs(pP.y() - c_here.y()) < 2.0 * window) {
          for (int m = m0; m <= m1; ++m) {
            const double d = (pP - path[static_cast<std::size_t>(m)]).norm() - radius[static_cast<std::size_t>(m)];
            d_canal = std::min(d_canal, d);
          }
          d_canal = std::max(d_canal, (pP - apex_c).dot(apex_t));  // closed flat at the apex
        }
        const double d_void = tooth.void_radius > 0 ? (pP - void_P).norm() - tooth.void_radius : 1.0;
        const double d_hollow = std::min({d_access, d_canal, d_void});
        const double d_material = std::max(d_tooth, -d_hollow);
        const double occupancy = std::clamp(0.5 - d_material / vox, 0.0, 1.0);
        const double rel = std::min(1.0, rho / std::max(R, 1e-9));
        const double dentin = scanner.dentin_level * (1.0 - scanner.cupping * (1.0 - rel * rel));
        double v = scanner.air_level + occupancy * (dentin - scanner.air_level) + scanner.noise_sigma * rng.gaussian();
        v = std::clamp(std::round(v), 0.0, 65535.0);
        values[static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx) + static_cast<std::size_t>(i)] =
            static_cast<std::uint16_t>(v);
      }
    }
    if (!slice(k, values, error)) return false;
  }
  return true;
}

bool writePng16(const std::string& path, int width, int height, const std::vector<std::uint16_t>& values,
                std::string& error) {
  if (values.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    error = path + ": the slice has " + std::to_string(values.size()) + " values, not width x height";
    return false;
  }
  // O_EXCL: a slice is never overwritten.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    error = path + ": " + std::strerror(errno);
    return false;
  }
  FILE* f = ::fdopen(fd, "wb");
  if (f == nullptr) {
    error = path + ": " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  std::vector<png_byte> row(static_cast<std::size_t>(width) * 2);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  volatile bool ok = png != nullptr && info != nullptr;
  if (ok && setjmp(png_jmpbuf(png)) != 0) {
    ok = false;  // libpng reported an error (the disk refused a write, say)
  } else if (ok) {
    png_init_io(png, f);
    png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 16, PNG_COLOR_TYPE_GRAY,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 3);
    png_write_info(png, info);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        const std::uint16_t v = values[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)];
        row[2 * static_cast<std::size_t>(x)] = static_cast<png_byte>(v >> 8);  // PNG is big-endian
        row[2 * static_cast<std::size_t>(x) + 1] = static_cast<png_byte>(v & 0xFF);
      }
      png_write_row(png, row.data());
    }
    png_write_end(png, nullptr);
  }
  png_destroy_write_struct(png != nullptr ? &png : nullptr, info != nullptr ? &info : nullptr);
  const bool flushed = std::fflush(f) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !flushed || !closed) {
    error = path + ": the PNG could not be written" + (errno != 0 ? std::string(" (") + std::strerror(errno) + ")" : "");
    return false;
  }
  return true;
}

std::string scanDescription(const ToothPhantom& tooth, const ScannerConfig& scanner) {
  const ScanGeometry g = scanGeometry(tooth, scanner);
  char buf[2048];
  const auto& m = tooth.canal;
  std::string model = std::string(m.name);
  char num[128];
  std::snprintf(num, sizeof num, " %.17g %.17g %.17g", m.length_mm, m.entrance_radius_mm, m.apex_radius_mm);
  model += num;
  for (double c : m.g) {
    std::snprintf(num, sizeof num, " %.17g", c);
    model += num;
  }
  for (double c : m.h) {
    std::snprintf(num, sizeof num, " %.17g", c);
    model += num;
  }
  std::snprintf(num, sizeof num, " %.17g", m.radius_exponent);
  model += num;
  std::snprintf(buf, sizeof buf,
                "# A simulated micro-CT scan (sim/micro_ct.h): slice_NNNN.png, slice k at z = k * voxel.\n"
                "voxel_mm = %.6f\n"
                "size_voxels = %d %d %d\n"
                "entrance_mm = %.6f %.6f %.6f\n"
                "top_face_mm = %.6f\n"
                "tooth_bottom_mm = %.6f\n"
                "true_length_mm = %.6f\n"
                "true_volume_mm3 = %.6f\n"
                "shaped_profile = %s\n"
                "tilt_deg = %.4f\n"
                "noise_sigma = %.1f\n"
                "seed = %llu\n",
                scanner.voxel * 1e3, g.nx, g.ny, g.nz, g.entrance_V.x() * 1e3, g.entrance_V.y() * 1e3,
                g.entrance_V.z() * 1e3, g.top_face_z * 1e3, g.tooth_bottom_z * 1e3, m.length_mm,
                trueCanalVolume(tooth) * 1e9, tooth.radius_samples.empty() ? "no" : "yes", scanner.tilt * 180.0 / kPi,
                scanner.noise_sigma,
                static_cast<unsigned long long>(scanner.seed));
  std::string out = buf;
  out += "canal_model = " + model + "\n";
  return out;
}

bool writePngStack(const ToothPhantom& tooth, const ScannerConfig& scanner, const std::string& dir,
                   std::string& error) {
  if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
    error = dir + ": " + std::strerror(errno);
    return false;
  }
  const ScanGeometry g = scanGeometry(tooth, scanner);
  const bool scanned = scanTooth(
      tooth, scanner,
      [&](int k, const std::vector<std::uint16_t>& values, std::string& err) {
        char name[32];
        std::snprintf(name, sizeof name, "/slice_%04d.png", k);
        return writePng16(dir + name, g.nx, g.ny, values, err);
      },
      error);
  if (!scanned) return false;
  const std::string text = scanDescription(tooth, scanner);
  const std::string path = dir + "/scan.txt";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    error = path + ": " + std::strerror(errno);
    return false;
  }
  const bool written = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  const bool closed = ::close(fd) == 0;
  if (!written || !closed) {
    error = path + ": the description could not be written";
    return false;
  }
  return true;
}

}  // namespace dentibot::sim
