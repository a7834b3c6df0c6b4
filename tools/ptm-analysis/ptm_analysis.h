// PTM design analyses (SPEC 5.1): error sensitivity by Monte Carlo,
// workspace, warm-started tracking along a random trajectory, and string
// interference. Pure computations, deterministic from a seed; reporting is
// in report.h. Lengths in m inside, reported in mm.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dentibot/control/ptm.h"

namespace dentibot::ptm_analysis {

using control::PtmGeometry;
using control::Transform;
using control::Vec3;

using Progress = std::function<void(double fraction)>;

// ---------------------------------------------------------------- types
struct PtmType {
  std::string name;         // "1-1-1-1-1-1", "3-2-1/A", ...
  std::string description;  // how its anchor joints were chosen
  PtmGeometry geometry;
  std::vector<std::vector<int>> groups;  // strings (0-based) sharing an anchor joint
};

// Anchor joints of a grouped type: one joint per group at the centroid of
// the group's 1-1-1-1-1-1 anchors; base points unchanged.
PtmGeometry groupedGeometry(const PtmGeometry& base, const std::vector<std::vector<int>>& groups);
std::vector<PtmType> ptmTypes();

control::PtmSolver solverFor(const PtmGeometry& g, const Transform& T_B_A_nominal);

// ---------------------------------------------------------------- sensitivity
struct SensitivityRow {
  std::string type;
  double e_mm = 0;
  double pos_max_mm = 0, pos_mean_mm = 0, pos_p99_mm = 0;
  double ori_max_deg = 0, ori_mean_deg = 0;
  int converged = 0;
  int n = 0;
};

struct SensitivityConfig {
  int samples = 10000;
  std::vector<double> e_m;           // noise levels (uniform +-e per string)
  double guess_offset = 0.020;       // m, initial guess this far from the truth
  std::uint32_t seed = 1;
};
SensitivityConfig defaultSensitivityConfig();

// Error of the origin of {A} (= the file tip at the nominal pose) and of the
// orientation, over the converged solves.
SensitivityRow sensitivityAt(const PtmType& type, const Transform& T_B_A_nominal, double e_m, int samples,
                             double guess_offset, std::uint32_t seed);
std::vector<SensitivityRow> runSensitivity(const std::vector<PtmType>& types, const Transform& T_B_A_nominal,
                                           const SensitivityConfig& cfg, const Progress& progress);

// ---------------------------------------------------------------- workspace
struct WorkspaceConfig {
  double cube = 0.040;          // m, edge, centred on the nominal position, axes of {B}
  double resolution = 0.0005;   // m
  double dexterity = control::degToRad(5.0);  // roll/pitch that must all be valid
  int dexterity_steps = 5;      // per angle: -d .. +d
};

struct WorkspaceResult {
  WorkspaceConfig config;
  int n = 0;                       // points per axis
  std::vector<std::uint8_t> inside;  // n^3, index (ix * n + iy) * n + iz
  long inside_count = 0;
  double fraction = 0;
  bool s1_inside = false;
  long s1_points = 0, s1_points_outside = 0;
  double s1_geometric_margin_m = 0;  // from the S1 cylinder to the nearest point outside
  double s1_stroke_margin_m = 0;     // least remaining stroke over the S1 cylinder x dexterity
  double offset(int i) const { return -0.5 * config.cube + i * config.resolution; }
};

// True when every orientation of the dexterity grid keeps every string in stroke.
bool workspacePointInside(const control::PtmSolver& s, const Transform& T_B_A_nominal, const Vec3& d,
                          const WorkspaceConfig& cfg, double* min_stroke_left = nullptr);
WorkspaceResult runWorkspace(const Transform& T_B_A_nominal, const WorkspaceConfig& cfg, const Progress& progress);

// ---------------------------------------------------------------- trajectory
struct TrajectoryConfig {
  double duration = 5000.0;   // s
  double dt = 0.01;           // s
  double max_speed = 0.0025;  // m/s
  double max_angular_speed = control::degToRad(1.0);  // rad/s
  double tilt = control::degToRad(10.0);  // roll/pitch bound
  double yaw = control::degToRad(5.0);    // yaw bound
  std::uint32_t seed = 1;
};

struct TrajectorySample {
  Transform T_B_A;  // truth
};

// Random motion inside the S1 cylinder: an Ornstein-Uhlenbeck velocity,
// capped in speed, reflected at the cylinder's wall and ends; angles the
// same way within their bounds. Calls visit(k, t, T_B_A) for each sample.
void generateTrajectory(const Transform& T_B_A_nominal, const TrajectoryConfig& cfg,
                        const std::function<void(long, double, const Transform&)>& visit);

struct TrajectoryResult {
  long samples = 0;
  long converged = 0;
  long jumps = 0;  // estimate more than 1 um / 1e-5 rad off the truth
  double max_pos_err_m = 0, max_ori_err_rad = 0;
  int max_iterations = 0;
  double mean_iterations = 0;
  double max_speed_seen = 0;  // m/s, of the generated motion
  std::vector<std::array<double, 6>> trace;  // every 1 s: t, x, y, z (mm, relative to nominal), pos err, ori err
};
TrajectoryResult runTrajectory(const Transform& T_B_A_nominal, const TrajectoryConfig& cfg, const Progress& progress);

// ---------------------------------------------------------------- interference
struct HandpiecePrism {
  Vec3 axis_point_B;   // bottom centre
  double height;       // m, along +z_B
  double circumradius; // m
  std::array<Vec3, 6> bottom, top;  // vertices at 0, 60, ..., 300 deg about z_B
};
// Prism enclosing the handpiece around the file axis (docs/ptm/README.md for
// the choice of size).
HandpiecePrism makeHandpiecePrism(const Vec3& bottom_centre_B, double height, double circumradius);
HandpiecePrism defaultHandpiecePrism(const Transform& T_B_A_nominal);

struct PairStats {
  std::string name;  // "s1-s2", "s1-e3" (string 1 vs prism edge 3)
  bool string_string = false;
  double min_m = 1e9, max_m = 0;
  std::vector<std::uint32_t> histogram;  // 0.01 mm bins
  long count = 0;
  double quantile(double q) const;  // m
};

struct InterferenceResult {
  HandpiecePrism prism;
  double string_radius = 0;
  std::vector<PairStats> pairs;         // 15 string-string, then 24 string-edge
  std::array<long, 6> capsule_hits{};   // samples where string i's capsule intersects the prism (GJK)
  std::array<double, 6> max_penetration_m{};  // MPR depth when it does
  long samples = 0;
  double min_string_string_m = 1e9, min_string_edge_m = 1e9;
  double nominal_axis_clearance_m = 0;  // nearest string to the prism's axis segment at the nominal pose
};

// The edges on string i's side (the four hexagon vertices with y >= 0 for
// strings 1-3 on the +y side, y <= 0 for 4-6).
std::array<int, 4> edgesOnSide(int string_index, const PtmGeometry& g);

// libccd: does the capsule (segment p0-p1, radius r) intersect the prism?
// depth (optional) gets the MPR penetration depth when it does.
bool capsuleIntersectsPrism(const Vec3& p0, const Vec3& p1, double radius, const HandpiecePrism& prism,
                            double* depth = nullptr);

// Smallest distance between any two strings at one pose.
double minStringClearance(const PtmGeometry& g, const Transform& T_B_A, int* pair_i = nullptr, int* pair_j = nullptr);

InterferenceResult runInterference(const Transform& T_B_A_nominal, const TrajectoryConfig& cfg, double string_radius,
                                   const Progress& progress);

}  // namespace dentibot::ptm_analysis
