#include "ptm_analysis.h"

#include <ccd/ccd.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include "dentibot/control/ptm_workspace.h"
#include "dentibot/control/segment_distance.h"
#include "dentibot/control/system_geometry.h"

namespace dentibot::ptm_analysis {

using namespace control;

// ---------------------------------------------------------------- types

PtmGeometry groupedGeometry(const PtmGeometry& base, const std::vector<std::vector<int>>& groups) {
  PtmGeometry g = base;
  for (const auto& grp : groups) {
    Vec3 c = Vec3::Zero();
    for (int i : grp) c += base.a_A[static_cast<std::size_t>(i)];
    c /= static_cast<double>(grp.size());
    for (int i : grp) g.a_A[static_cast<std::size_t>(i)] = c;
  }
  return g;
}

std::vector<PtmType> ptmTypes() {
  const PtmGeometry base = ptmPublishedGeometry();
  std::vector<PtmType> t;
  t.push_back({"1-1-1-1-1-1", "six anchor joints (SPEC 5)", base, {{0}, {1}, {2}, {3}, {4}, {5}}});
  const std::vector<std::pair<std::string, std::vector<std::vector<int>>>> grouped = {
      {"3-2-1/A", {{0, 1, 2}, {3, 5}, {4}}},  // one side on one joint; the other side's column pair b4,b6; b5 alone
      {"3-2-1/B", {{3, 4, 5}, {0, 1}, {2}}},  // mirror: the -y side on one joint
      {"2-2-2/A", {{0, 1}, {3, 5}, {2, 4}}},  // the two columns (b1,b2), (b4,b6); the outer pots b3,b5 together
      {"2-2-2/B", {{0, 2}, {3, 4}, {1, 5}}},  // per side the lower pair; the two top pots b2,b6 together
  };
  for (const auto& [name, groups] : grouped) {
    std::ostringstream d;
    d << "anchor joints at the centroids of the 1-1-1-1-1-1 anchors of the string groups";
    for (const auto& grp : groups) {
      d << " {";
      for (std::size_t k = 0; k < grp.size(); ++k) d << (k ? "," : "") << grp[k] + 1;
      d << "}";
    }
    t.push_back({name, d.str(), groupedGeometry(base, groups), groups});
  }
  return t;
}

PtmSolver solverFor(const PtmGeometry& g, const Transform& N) {
  return PtmSolver(g, PtmSolver::strokeAt(g, N, kPtmHalfStroke), PtmSolverConfig{});
}

// ---------------------------------------------------------------- sensitivity

SensitivityConfig defaultSensitivityConfig() {
  SensitivityConfig c;
  for (int i = 0; i <= 10; ++i) c.e_m.push_back(0.05e-3 * i);
  return c;
}

namespace {
Vec3 randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> N(0, 1);
  Vec3 v;
  do {
    v = Vec3(N(rng), N(rng), N(rng));
  } while (v.norm() < 1e-9);
  return v.normalized();
}
}  // namespace

SensitivityRow sensitivityAt(const PtmType& type, const Transform& N, double e, int samples, double guess_offset,
                             std::uint32_t seed) {
  const PtmSolver s = solverFor(type.geometry, N);
  const StringLengths l0 = s.inverseKinematics(N);
  // Seed per (type, e) so each cell is reproducible on its own.
  std::uint64_t h = seed;
  for (char c : type.name) h = h * 1099511628211ULL + static_cast<unsigned char>(c);
  h = h * 1099511628211ULL + static_cast<std::uint64_t>(std::llround(e * 1e9));
  std::mt19937_64 rng(h);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<double> pos;
  pos.reserve(static_cast<std::size_t>(samples));
  SensitivityRow row;
  row.type = type.name;
  row.e_mm = e * 1e3;
  row.n = samples;
  double sum_p = 0, sum_o = 0;
  for (int k = 0; k < samples; ++k) {
    StringLengths l = l0;
    for (int i = 0; i < kPtmStrings; ++i) l[i] += e * U(rng);
    PoseVector guess = poseFromTransform(N);
    guess.p.head<3>() += randomUnit(rng) * guess_offset;
    const PtmSolution sol = s.forwardKinematics(l, guess);
    if (!sol.ok()) continue;
    ++row.converged;
    const Transform E = transformFromPose(sol.pose);
    const double ep = (E.t - N.t).norm();
    const double eo = rotationVector(E.R * N.R.transpose()).norm();
    pos.push_back(ep);
    sum_p += ep;
    sum_o += eo;
    row.pos_max_mm = std::max(row.pos_max_mm, ep * 1e3);
    row.ori_max_deg = std::max(row.ori_max_deg, radToDeg(eo));
  }
  if (row.converged > 0) {
    row.pos_mean_mm = sum_p / row.converged * 1e3;
    row.ori_mean_deg = radToDeg(sum_o / row.converged);
    std::sort(pos.begin(), pos.end());
    const auto idx = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(pos.size()))) - 1;
    row.pos_p99_mm = pos[std::min(idx, pos.size() - 1)] * 1e3;
  }
  return row;
}

std::vector<SensitivityRow> runSensitivity(const std::vector<PtmType>& types, const Transform& N,
                                           const SensitivityConfig& cfg, const Progress& progress) {
  std::vector<SensitivityRow> rows;
  const double total = static_cast<double>(types.size() * cfg.e_m.size());
  for (const auto& t : types) {
    for (double e : cfg.e_m) {
      rows.push_back(sensitivityAt(t, N, e, cfg.samples, cfg.guess_offset, cfg.seed));
      if (progress) progress(static_cast<double>(rows.size()) / total);
    }
  }
  return rows;
}

// ---------------------------------------------------------------- workspace

bool workspacePointInside(const PtmSolver& s, const Transform& N, const Vec3& d, const WorkspaceConfig& cfg,
                          double* min_stroke_left) {
  double left = 1e9;
  const int m = std::max(2, cfg.dexterity_steps);
  bool ok = true;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      const double roll = cfg.dexterity * (2.0 * i / (m - 1) - 1.0);
      const double pitch = cfg.dexterity * (2.0 * j / (m - 1) - 1.0);
      const Transform T = Transform::fromParts(rotX(roll) * rotY(pitch) * N.R, N.t + d);
      const StringLengths l = s.inverseKinematics(T);
      const double use = (l - s.stroke().nominal_length).cwiseAbs().maxCoeff();
      left = std::min(left, s.stroke().half_stroke - use);
      if (use > s.stroke().half_stroke) {
        ok = false;
        if (min_stroke_left == nullptr) return false;
      }
    }
  }
  if (min_stroke_left != nullptr) *min_stroke_left = left;
  return ok;
}

namespace {
bool inS1(const Vec3& d, const S1Workspace& ws) {
  return std::fabs(d.z()) <= 0.5 * ws.height + 1e-12 && std::hypot(d.x(), d.y()) <= 0.5 * ws.diameter + 1e-12;
}
// Distance from a point to the solid S1 cylinder (0 inside).
double distanceToS1(const Vec3& d, const S1Workspace& ws) {
  const double dr = std::max(0.0, std::hypot(d.x(), d.y()) - 0.5 * ws.diameter);
  const double dz = std::max(0.0, std::fabs(d.z()) - 0.5 * ws.height);
  return std::hypot(dr, dz);
}
}  // namespace

WorkspaceResult runWorkspace(const Transform& N, const WorkspaceConfig& cfg, const Progress& progress) {
  const PtmSolver s = solverFor(ptmPublishedGeometry(), N);
  const S1Workspace ws;
  WorkspaceResult r;
  r.config = cfg;
  r.n = static_cast<int>(std::lround(cfg.cube / cfg.resolution)) + 1;
  const auto n = static_cast<std::size_t>(r.n);
  r.inside.assign(n * n * n, 0);
  r.s1_stroke_margin_m = 1e9;
  r.s1_geometric_margin_m = 1e9;
  for (int ix = 0; ix < r.n; ++ix) {
    for (int iy = 0; iy < r.n; ++iy) {
      for (int iz = 0; iz < r.n; ++iz) {
        const Vec3 d(r.offset(ix), r.offset(iy), r.offset(iz));
        const bool s1 = inS1(d, ws);
        double left = 0;
        const bool in = workspacePointInside(s, N, d, cfg, s1 ? &left : nullptr);
        r.inside[(static_cast<std::size_t>(ix) * n + static_cast<std::size_t>(iy)) * n + static_cast<std::size_t>(iz)] =
            in ? 1 : 0;
        r.inside_count += in ? 1 : 0;
        if (s1) {
          ++r.s1_points;
          if (!in) ++r.s1_points_outside;
          r.s1_stroke_margin_m = std::min(r.s1_stroke_margin_m, left);
        }
        if (!in) r.s1_geometric_margin_m = std::min(r.s1_geometric_margin_m, distanceToS1(d, ws));
      }
    }
    if (progress) progress(static_cast<double>(ix + 1) / r.n);
  }
  r.fraction = static_cast<double>(r.inside_count) / static_cast<double>(n * n * n);
  r.s1_inside = r.s1_points_outside == 0;
  return r;
}

// ---------------------------------------------------------------- trajectory

void generateTrajectory(const Transform& N, const TrajectoryConfig& cfg,
                        const std::function<void(long, double, const Transform&)>& visit) {
  const S1Workspace ws;
  std::mt19937_64 rng(cfg.seed * 0x9E3779B97F4A7C15ULL + 17);
  std::normal_distribution<double> G(0, 1);
  const double tau = 5.0;  // s, correlation time of the velocity
  const double sig_v = cfg.max_speed, sig_w = cfg.max_angular_speed;
  Vec3 d = Vec3::Zero(), v = Vec3::Zero();
  Vec3 ang = Vec3::Zero(), w = Vec3::Zero();  // roll, pitch, yaw
  const long steps = std::lround(cfg.duration / cfg.dt);
  const double a = std::exp(-cfg.dt / tau), b = std::sqrt(1 - a * a);
  const Vec3 ang_max(cfg.tilt, cfg.tilt, cfg.yaw);
  for (long k = 0; k <= steps; ++k) {
    visit(k, k * cfg.dt, s1WorkspacePose(N, d.z(), std::hypot(d.x(), d.y()), std::atan2(d.y(), d.x()), ang.x(),
                                          ang.y(), ang.z()));
    for (int i = 0; i < 3; ++i) {
      v[i] = a * v[i] + b * sig_v * G(rng);
      w[i] = a * w[i] + b * sig_w * G(rng);
    }
    if (v.norm() > cfg.max_speed) v *= cfg.max_speed / v.norm();
    if (w.norm() > cfg.max_angular_speed) w *= cfg.max_angular_speed / w.norm();
    Vec3 dn = d + v * cfg.dt;
    // Reflect at the ends and at the wall.
    if (std::fabs(dn.z()) > 0.5 * ws.height) {
      v.z() = -v.z();
      dn.z() = d.z() + v.z() * cfg.dt;
    }
    const double rmax = 0.5 * ws.diameter;
    if (std::hypot(dn.x(), dn.y()) > rmax) {
      const Vec3 nrm = Vec3(dn.x(), dn.y(), 0).normalized();
      v -= 2 * v.dot(nrm) * nrm;
      dn = d + v * cfg.dt;
      if (std::hypot(dn.x(), dn.y()) > rmax) {
        const double s = rmax / std::hypot(dn.x(), dn.y());
        dn.x() *= s;
        dn.y() *= s;
      }
    }
    d = dn;
    for (int i = 0; i < 3; ++i) {
      double an = ang[i] + w[i] * cfg.dt;
      if (std::fabs(an) > ang_max[i]) {
        w[i] = -w[i];
        an = ang[i] + w[i] * cfg.dt;
      }
      ang[i] = an;
    }
  }
}

TrajectoryResult runTrajectory(const Transform& N, const TrajectoryConfig& cfg, const Progress& progress) {
  const PtmSolver s = solverFor(ptmPublishedGeometry(), N);
  TrajectoryResult r;
  PoseVector guess = poseFromTransform(N);
  long iter_sum = 0;
  const long steps = std::lround(cfg.duration / cfg.dt);
  const long every = std::max(1L, std::lround(1.0 / cfg.dt));
  Vec3 prev_t = N.t;
  generateTrajectory(N, cfg, [&](long k, double t, const Transform& T) {
    if (k > 0) r.max_speed_seen = std::max(r.max_speed_seen, (T.t - prev_t).norm() / cfg.dt);
    prev_t = T.t;
    const PtmSolution sol = s.forwardKinematics(s.inverseKinematics(T), guess);
    ++r.samples;
    iter_sum += sol.iterations;
    r.max_iterations = std::max(r.max_iterations, sol.iterations);
    double ep = 1e9, eo = 1e9;
    if (sol.ok()) {
      ++r.converged;
      guess = sol.pose;
      const Transform E = transformFromPose(sol.pose);
      ep = (E.t - T.t).norm();
      eo = rotationVector(E.R * T.R.transpose()).norm();
      r.max_pos_err_m = std::max(r.max_pos_err_m, ep);
      r.max_ori_err_rad = std::max(r.max_ori_err_rad, eo);
    }
    if (ep > 1e-6 || eo > 1e-5) ++r.jumps;
    if (k % every == 0) {
      const Vec3 d = T.t - N.t;
      r.trace.push_back({t, d.x() * 1e3, d.y() * 1e3, d.z() * 1e3, ep * 1e3, radToDeg(eo)});
    }
    if (progress && k % 20000 == 0) progress(static_cast<double>(k) / static_cast<double>(steps));
  });
  r.mean_iterations = static_cast<double>(iter_sum) / static_cast<double>(std::max(1L, r.samples));
  if (progress) progress(1.0);
  return r;
}

// ---------------------------------------------------------------- interference

HandpiecePrism makeHandpiecePrism(const Vec3& c, double height, double R) {
  HandpiecePrism p{c, height, R, {}, {}};
  for (std::size_t k = 0; k < 6; ++k) {
    const double a = kPi / 3.0 * static_cast<double>(k);
    p.bottom[k] = c + Vec3(R * std::cos(a), R * std::sin(a), 0);
    p.top[k] = p.bottom[k] + Vec3(0, 0, height);
  }
  return p;
}

HandpiecePrism defaultHandpiecePrism(const Transform& N) {
  // The handpiece head starts where the file's 5 mm shank enters it, above
  // the top of the working part ({F} origin, 16 mm above the tip at the
  // nominal pose), and runs up along +z_B past the base points. The
  // circumradius: 9 mm (docs/ptm/README.md).
  const Vec3 tip = N.t;
  return makeHandpiecePrism(tip + Vec3(0, 0, 0.016 + 0.005), 0.060, 0.009);
}

double PairStats::quantile(double q) const {
  const auto target = static_cast<long>(std::ceil(q * static_cast<double>(count)));
  long acc = 0;
  for (std::size_t b = 0; b < histogram.size(); ++b) {
    acc += histogram[b];
    if (acc >= std::max(1L, target)) return (static_cast<double>(b) + 0.5) * 1e-5;
  }
  return max_m;
}

std::array<int, 4> edgesOnSide(int i, const PtmGeometry& g) {
  // Vertices at 0, 60, ..., 300 deg: y >= 0 for 0, 60, 120, 180; y <= 0 for 180, 240, 300, 0.
  if (g.b_B[static_cast<std::size_t>(i)].y() >= 0) return {0, 1, 2, 3};
  return {3, 4, 5, 0};
}

namespace {
struct CcdCapsule {
  Vec3 p0, p1;
  double r;
};
void capsuleSupport(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto* c = static_cast<const CcdCapsule*>(obj);
  const Vec3 d(dir->v[0], dir->v[1], dir->v[2]);
  const Vec3& e = d.dot(c->p0) >= d.dot(c->p1) ? c->p0 : c->p1;
  const double n = d.norm();
  const Vec3 s = n > 0 ? Vec3(e + c->r * d / n) : e;
  out->v[0] = s.x();
  out->v[1] = s.y();
  out->v[2] = s.z();
}
void capsuleCenter(const void* obj, ccd_vec3_t* out) {
  const auto* c = static_cast<const CcdCapsule*>(obj);
  const Vec3 m = 0.5 * (c->p0 + c->p1);
  out->v[0] = m.x();
  out->v[1] = m.y();
  out->v[2] = m.z();
}
void prismSupport(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto* p = static_cast<const HandpiecePrism*>(obj);
  const Vec3 d(dir->v[0], dir->v[1], dir->v[2]);
  const Vec3* best = &p->bottom[0];
  double bd = d.dot(*best);
  for (std::size_t k = 0; k < 6; ++k) {
    for (const Vec3* v : {&p->bottom[k], &p->top[k]}) {
      const double x = d.dot(*v);
      if (x > bd) {
        bd = x;
        best = v;
      }
    }
  }
  out->v[0] = best->x();
  out->v[1] = best->y();
  out->v[2] = best->z();
}
void prismCenter(const void* obj, ccd_vec3_t* out) {
  const auto* p = static_cast<const HandpiecePrism*>(obj);
  const Vec3 m = p->axis_point_B + Vec3(0, 0, 0.5 * p->height);
  out->v[0] = m.x();
  out->v[1] = m.y();
  out->v[2] = m.z();
}
}  // namespace

bool capsuleIntersectsPrism(const Vec3& p0, const Vec3& p1, double radius, const HandpiecePrism& prism, double* depth) {
  const CcdCapsule cap{p0, p1, radius};
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = capsuleSupport;
  ccd.support2 = prismSupport;
  ccd.center1 = capsuleCenter;
  ccd.center2 = prismCenter;
  ccd.max_iterations = 200;
  const bool hit = ccdGJKIntersect(&cap, &prism, &ccd) != 0;
  if (hit && depth != nullptr) {
    ccd_real_t dep = 0;
    ccd_vec3_t dir, pos;
    *depth = ccdMPRPenetration(&cap, &prism, &ccd, &dep, &dir, &pos) == 0 ? dep : 0.0;
  }
  return hit;
}

namespace {
// "sI-sJ" or "sI-eK" (1-based).
std::string pairName(char kind, int i, int j) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "s%d-%c%d", i + 1, kind, j + 1);
  return buf;
}
}  // namespace

double minStringClearance(const PtmGeometry& g, const Transform& T, int* pi, int* pj) {
  double m = 1e9;
  for (int i = 0; i < 6; ++i) {
    for (int j = i + 1; j < 6; ++j) {
      const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
      const double d = segmentDistance(g.b_B[a], T.apply(g.a_A[a]), g.b_B[b], T.apply(g.a_A[b])).distance;
      if (d < m) {
        m = d;
        if (pi) *pi = i;
        if (pj) *pj = j;
      }
    }
  }
  return m;
}

InterferenceResult runInterference(const Transform& N, const TrajectoryConfig& cfg, double string_radius,
                                   const Progress& progress) {
  const PtmGeometry g = ptmPublishedGeometry();
  InterferenceResult r;
  r.prism = defaultHandpiecePrism(N);
  r.string_radius = string_radius;
  r.nominal_axis_clearance_m = 1e9;
  for (std::size_t i = 0; i < 6; ++i) {
    const Vec3 top = r.prism.axis_point_B + Vec3(0, 0, r.prism.height);
    r.nominal_axis_clearance_m = std::min(
        r.nominal_axis_clearance_m, segmentDistance(g.b_B[i], N.apply(g.a_A[i]), r.prism.axis_point_B, top).distance);
  }
  constexpr std::size_t kBins = 10000;  // 0.01 mm bins up to 100 mm
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j) {
      PairStats p;
      p.name = pairName('s', i, j);
      p.string_string = true;
      p.histogram.assign(kBins, 0);
      r.pairs.push_back(p);
    }
  for (int i = 0; i < 6; ++i)
    for (int e : edgesOnSide(i, g)) {
      PairStats p;
      p.name = pairName('e', i, e);
      p.histogram.assign(kBins, 0);
      r.pairs.push_back(p);
    }
  auto add = [&](PairStats& p, double d) {
    p.min_m = std::min(p.min_m, d);
    p.max_m = std::max(p.max_m, d);
    ++p.count;
    ++p.histogram[std::min(kBins - 1, static_cast<std::size_t>(d / 1e-5))];
  };
  const long steps = std::lround(cfg.duration / cfg.dt);
  generateTrajectory(N, cfg, [&](long k, double, const Transform& T) {
    std::array<Vec3, 6> a;
    for (std::size_t i = 0; i < 6; ++i) a[i] = T.apply(g.a_A[i]);
    std::size_t idx = 0;
    for (std::size_t i = 0; i < 6; ++i)
      for (std::size_t j = i + 1; j < 6; ++j) {
        const double d = segmentDistance(g.b_B[i], a[i], g.b_B[j], a[j]).distance;
        add(r.pairs[idx++], d);
        r.min_string_string_m = std::min(r.min_string_string_m, d);
      }
    for (std::size_t i = 0; i < 6; ++i) {
      for (int e : edgesOnSide(static_cast<int>(i), g)) {
        const auto ei = static_cast<std::size_t>(e);
        const double d = segmentDistance(g.b_B[i], a[i], r.prism.bottom[ei], r.prism.top[ei]).distance;
        add(r.pairs[idx++], d);
        r.min_string_edge_m = std::min(r.min_string_edge_m, d);
      }
      double depth = 0;
      if (capsuleIntersectsPrism(g.b_B[i], a[i], string_radius, r.prism, &depth)) {
        ++r.capsule_hits[i];
        r.max_penetration_m[i] = std::max(r.max_penetration_m[i], depth);
      }
    }
    ++r.samples;
    if (progress && k % 20000 == 0) progress(static_cast<double>(k) / static_cast<double>(steps));
  });
  if (progress) progress(1.0);
  return r;
}

}  // namespace dentibot::ptm_analysis
