// PTM design analyses: answers known without the analysis code — zero noise
// gives zero error, a crossing built by hand is found, a pose beyond the
// stroke is excluded, the grouped types are built as stated, and libccd's
// capsule/prism intersection agrees with hand-placed segments.
#include <gtest/gtest.h>

#include <set>

#include "ptm_analysis.h"

using namespace dentibot::ptm_analysis;
using namespace dentibot::control;

TEST(PtmAnalysis, ZeroNoiseGivesNumericallyZeroError) {
  const auto types = ptmTypes();
  const SensitivityRow r = sensitivityAt(types[0], ptmNominalPose(), 0.0, 300, 0.020, 7);
  EXPECT_EQ(r.converged, 300);
  EXPECT_LT(r.pos_max_mm, 1e-9);
  EXPECT_LT(r.ori_max_deg, 1e-7);
}

TEST(PtmAnalysis, NoiseGivesErrorThatGrowsWithIt) {
  const auto types = ptmTypes();
  const SensitivityRow a = sensitivityAt(types[0], ptmNominalPose(), 0.1e-3, 500, 0.020, 7);
  const SensitivityRow b = sensitivityAt(types[0], ptmNominalPose(), 0.3e-3, 500, 0.020, 7);
  EXPECT_GT(a.pos_mean_mm, 0.0);
  // Small-noise regime: the error is linear in e (here within 20 %).
  EXPECT_NEAR(b.pos_mean_mm / a.pos_mean_mm, 3.0, 0.6);
  EXPECT_LE(a.pos_p99_mm, a.pos_max_mm);
  EXPECT_LE(a.pos_mean_mm, a.pos_p99_mm);
}

TEST(PtmAnalysis, HandBuiltCrossingIsDetected) {
  // Strings 1 and 2 cross at (0.5, 0.5, 0) mm; the others far away.
  PtmGeometry g = ptmPublishedGeometry();
  g.b_B[0] = Vec3(0, 0, 0);
  g.a_A[0] = Vec3(1e-3, 1e-3, 0);
  g.b_B[1] = Vec3(1e-3, 0, 0);
  g.a_A[1] = Vec3(0, 1e-3, 0);
  int i = -1, j = -1;
  const double d = minStringClearance(g, Transform::identity(), &i, &j);
  EXPECT_LT(d, 1e-15);
  EXPECT_EQ(i, 0);
  EXPECT_EQ(j, 1);
  // Lift string 2 by 0.3 mm: the strings pass 0.3 mm apart.
  g.b_B[1].z() = 0.3e-3;
  g.a_A[1].z() = 0.3e-3;
  EXPECT_NEAR(minStringClearance(g, Transform::identity()), 0.3e-3, 1e-15);
}

TEST(PtmAnalysis, PoseBeyondStrokeIsOutsideTheWorkspace) {
  const Transform N = ptmNominalPose();
  const PtmSolver s = solverFor(ptmPublishedGeometry(), N);
  const WorkspaceConfig cfg;
  EXPECT_TRUE(workspacePointInside(s, N, Vec3::Zero(), cfg));
  // 25 mm along string 1 (from its base point to its anchor): that string
  // lengthens by exactly 25 mm, beyond its 19 mm half-stroke.
  const PtmGeometry g = ptmPublishedGeometry();
  const Vec3 far = 0.025 * (N.apply(g.a_A[0]) - g.b_B[0]).normalized();
  EXPECT_NEAR(s.inverseKinematics(Transform::fromParts(N.R, N.t + far))[0] - s.stroke().nominal_length[0], 0.025,
              1e-12);
  ASSERT_FALSE(s.withinStroke(s.inverseKinematics(Transform::fromParts(N.R, N.t + far))));
  EXPECT_FALSE(workspacePointInside(s, N, far, cfg));
  double left = 0;
  EXPECT_FALSE(workspacePointInside(s, N, far, cfg, &left));
  EXPECT_LT(left, 0.0);
}

TEST(PtmAnalysis, GroupedTypesAreBuiltAsStated) {
  const PtmGeometry base = ptmPublishedGeometry();
  for (const PtmType& t : ptmTypes()) {
    std::multiset<std::size_t> sizes;
    for (const auto& grp : t.groups) {
      sizes.insert(grp.size());
      Vec3 c = Vec3::Zero();
      for (int i : grp) c += base.a_A[static_cast<std::size_t>(i)];
      c /= static_cast<double>(grp.size());
      for (int i : grp) EXPECT_LT((t.geometry.a_A[static_cast<std::size_t>(i)] - c).norm(), 1e-15) << t.name;
    }
    // Base points are unchanged; every string belongs to exactly one group.
    std::set<int> all;
    for (const auto& grp : t.groups) all.insert(grp.begin(), grp.end());
    EXPECT_EQ(all.size(), 6u) << t.name;
    for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(t.geometry.b_B[i], base.b_B[i]);
    std::set<std::array<double, 3>> joints;
    for (const auto& a : t.geometry.a_A) joints.insert({a.x(), a.y(), a.z()});
    if (t.name.rfind("3-2-1", 0) == 0) {
      EXPECT_EQ(sizes, (std::multiset<std::size_t>{1, 2, 3})) << t.name;
      EXPECT_EQ(joints.size(), 3u);
    } else if (t.name.rfind("2-2-2", 0) == 0) {
      EXPECT_EQ(sizes, (std::multiset<std::size_t>{2, 2, 2})) << t.name;
      EXPECT_EQ(joints.size(), 3u);
    } else {
      EXPECT_EQ(t.name, "1-1-1-1-1-1");
      EXPECT_EQ(joints.size(), 6u);
    }
  }
}

TEST(PtmAnalysis, CapsulePrismIntersectionByLibccd) {
  // Prism of circumradius 9 mm from z = 0 to 60 mm about the z axis: its
  // flat faces are 9 cos 30 = 7.794 mm from the axis (faces normal at 30 deg).
  const HandpiecePrism p = makeHandpiecePrism(Vec3::Zero(), 0.060, 0.009);
  const double apothem = 0.009 * std::cos(kPi / 6);
  const Vec3 n(std::cos(kPi / 6), std::sin(kPi / 6), 0);  // normal of the face between vertices 0 and 1
  const Vec3 t(-n.y(), n.x(), 0);
  // A segment through the prism.
  EXPECT_TRUE(capsuleIntersectsPrism(Vec3(-0.03, 0, 0.03), Vec3(0.03, 0, 0.03), 0.25e-3, p));
  // Parallel to the face, 1 mm outside it: clear with r = 0.5 mm, touching with r = 1.5 mm.
  const Vec3 c = n * (apothem + 1e-3) + Vec3(0, 0, 0.03);
  EXPECT_FALSE(capsuleIntersectsPrism(c - 0.002 * t, c + 0.002 * t, 0.5e-3, p));
  double depth = 0;
  EXPECT_TRUE(capsuleIntersectsPrism(c - 0.002 * t, c + 0.002 * t, 1.5e-3, p, &depth));
  EXPECT_NEAR(depth, 0.5e-3, 1e-5);
  // Far above the top face.
  EXPECT_FALSE(capsuleIntersectsPrism(Vec3(0, 0, 0.07), Vec3(0.01, 0, 0.07), 0.25e-3, p));
}

TEST(PtmAnalysis, TrajectoryStaysInsideS1AndBelowSpeed) {
  TrajectoryConfig cfg;
  cfg.duration = 200.0;
  const Transform N = ptmNominalPose();
  double vmax = 0;
  Vec3 prev = N.t;
  long n = 0;
  generateTrajectory(N, cfg, [&](long k, double, const Transform& T) {
    const Vec3 d = T.t - N.t;
    EXPECT_LE(std::fabs(d.z()), 0.014 + 1e-12);
    EXPECT_LE(std::hypot(d.x(), d.y()), 0.0065 + 1e-12);
    if (k > 0) vmax = std::max(vmax, (T.t - prev).norm() / cfg.dt);
    prev = T.t;
    ++n;
  });
  EXPECT_EQ(n, 20001);
  EXPECT_LE(vmax, cfg.max_speed * (1 + 1e-9));
  EXPECT_GT(vmax, 0.5 * cfg.max_speed);
}
