// The rotary file cutting the canal, in open loop (prescribed file poses
// and speeds) against closed-form values: the file sizes, the wedge's axial
// push and the cutting torque integrated by hand over a straight conical
// canal, removal bounded by the file, debris growing and clearing, and the
// latched fracture and ledge.
#include <gtest/gtest.h>

#include <cmath>

#include "dentibot/sim/file_cutting.h"

using namespace dentibot;
using namespace dentibot::sim;
using control::Transform;
using control::Vec3;

namespace {
// Straight cone: radius 0.3 mm at the entrance to 0.1 mm at 12 mm.
CanalModel cone() {
  CanalModel m{};
  m.name[0] = 'K';
  m.length_mm = 12.0;
  m.entrance_radius_mm = 0.3;
  m.apex_radius_mm = 0.1;
  return m;
}
// The elastic laws far beyond where a real file would break or the wall yield.
CuttingConfig unbreakable() {
  CuttingConfig c;
  c.fracture_torque = c.fracture_force = 1e9;
  c.wall_yield_load = 1e12;
  c.axial_stiffness = 0.0;  // the laws on a rigid feed; the chain's compliance has its own test
  return c;
}
// A file of one straight taper (0.20 mm, 7 %), for the laws' closed forms.
FileSize straightFile() {
  FileSize f;
  f.tip_diameter = 0.20e-3;
  f.taper = 0.07;
  return f;
}
// {F} on the canal axis with the tip at depth d.
Transform fileAtDepth(double d, double L = 16e-3) {
  return Transform::fromParts(control::Mat3::Identity(), Vec3(0, 0, d - L));
}
}  // namespace

TEST(FileSize, ProTaperLikeSizes) {
  ASSERT_EQ(fileSizeCount(), 6);
  const FileSize* f1 = findFileSize("F1");
  ASSERT_NE(f1, nullptr);
  // F1: 0.20 mm and 7 % to D3, then the taper falls linearly to 2 % at D14:
  // d(5 mm) = 0.41 + 0.07 * 2 - 0.05 * 2^2 / 22 mm.
  EXPECT_NEAR(f1->radiusFromTip(0), 0.10e-3, 1e-15);
  EXPECT_NEAR(f1->radiusFromTip(2e-3), 0.5 * 0.34e-3, 1e-15);
  EXPECT_NEAR(f1->radiusFromTip(5e-3), 0.5 * (0.41 + 0.14 - 0.05 * 4.0 / 22.0) * 1e-3, 1e-15);
  EXPECT_NEAR(f1->radiusFromTip(16e-3), 0.5 * f1->diameter[14] + 0.5 * (f1->diameter[14] - f1->diameter[13]) * 2.0,
              1e-15);
  // S1: 0.17 mm, 2 % at the tip growing to D14 = 1.20 mm: d = 0.17 + 0.02 u + (0.75 / 196) u^2.
  const FileSize* s1 = findFileSize("S1");
  EXPECT_NEAR(s1->radiusFromTip(7e-3), 0.5 * (0.17 + 0.14 + 0.75 / 4.0) * 1e-3, 1e-15);
  EXPECT_NEAR(s1->radiusFromTip(14e-3), 0.6e-3, 1e-15);
  EXPECT_NEAR(s1->radiusFromTip(16e-3), 0.6e-3, 1e-15);  // capped at the 1.2 mm shaft
  // Linear between the millimetre marks.
  EXPECT_NEAR(s1->radiusFromTip(2.5e-3), 0.25 * (s1->diameter[2] + s1->diameter[3]), 1e-15);
  // Shapers' tapers grow towards the shank, finishers' fall above D3.
  for (const char* n : {"S1", "S2"}) {
    const FileSize& f = *findFileSize(n);
    for (int k = 1; k + 1 < FileSize::kKnots; ++k) {
      EXPECT_GT(f.diameter[k + 1] - f.diameter[k], f.diameter[k] - f.diameter[k - 1] - 1e-15) << n << " " << k;
    }
  }
  for (const char* n : {"F1", "F2", "F3"}) {
    const FileSize& f = *findFileSize(n);
    for (int k = 3; k + 1 < FileSize::kKnots; ++k) {
      EXPECT_LT(f.diameter[k + 1] - f.diameter[k], f.diameter[k] - f.diameter[k - 1] + 1e-15) << n << " " << k;
    }
  }
  // S2 and F1 share a tip but not a shape.
  EXPECT_EQ(findFileSize("S2")->tip_diameter, f1->tip_diameter);
  EXPECT_LT(findFileSize("S2")->radiusFromTip(2e-3), f1->radiusFromTip(2e-3));
  EXPECT_EQ(findFileSize("F4"), nullptr);
  EXPECT_EQ(findFileSize("F"), nullptr);
  EXPECT_LT(findFileSize("S1")->tip_diameter, findFileSize("F3")->tip_diameter);
}

TEST(CanalShaping, WedgePushAndTorqueMatchTheIntegralOverTheEngagedLength) {
  // Tip at 8 mm: the canal's radius r_c = a + kc u (mm, u from the tip, a
  // the radius at the tip's depth), the F1 file's r_f = 0.1 + kf u. Both
  // linear: the interference h(u) = (0.1 - a) + (kf - kc) u is positive
  // from u_star to the entrance (u = d).
  CanalProfile profile(cone());
  const CuttingConfig cfg = unbreakable();
  CanalShaping shaping(profile, cfg);
  const FileSize f = straightFile();
  const double d = 8e-3;
  const double kc = 0.2 / 12.0;
  const double a = 0.3e-3 - kc * d;
  const double kf = 0.035;
  const double u_star = (a - 0.1e-3) / (kf - kc);
  ASSERT_GT(u_star, 0.0);
  ASSERT_LT(u_star, d);
  const double h_max = (0.1e-3 - a) + (kf - kc) * d;
  const double radial = cfg.wall_stiffness * 0.5 * h_max * (d - u_star);
  const double push = radial * kc;  // the wall's inclination
  // Torque: integral of mu q r_f; q linear from 0, r_f linear.
  auto r_f = [&](double u) { return 0.1e-3 + kf * u; };
  double torque = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double u = u_star + (d - u_star) * (i + 0.5) / n;
    torque += cfg.wall_stiffness * ((0.1e-3 - a) + (kf - kc) * u) * r_f(u) * (d - u_star) / n;
  }
  const CuttingOutput still = shaping.step(f, fileAtDepth(d), 0.0, 0.0, 0.0, 1e-3);
  EXPECT_NEAR(still.radial_load, radial, 0.03 * radial);
  EXPECT_NEAR(-still.axial_force, push, 0.05 * push);
  EXPECT_EQ(still.torque, 0.0);
  EXPECT_EQ(still.removed_volume, 0.0);
  // Not rotating and pushed further in: wall friction resists too.
  const CuttingOutput sliding = shaping.step(f, fileAtDepth(d), 0.0, 1e-3, 0.0, 1e-3);
  // (Coulomb, regularised below 0.1 mm/s: at 1 mm/s 0.995 of mu Fr.)
  EXPECT_NEAR(-sliding.axial_force, push + cfg.rub_friction * still.radial_load * 1e-3 / std::hypot(1e-3, 1e-4),
              0.05 * push);
  // Backwards: rubbing only; forwards: cutting, mu_cut / mu_rub times more.
  const CuttingOutput back = shaping.step(f, fileAtDepth(d), -26.2, 0.0, 0.0, 1e-6);
  EXPECT_NEAR(back.torque, cfg.rub_friction * torque, 0.05 * cfg.rub_friction * torque);  // opposes -omega
  const CuttingOutput fwd = shaping.step(f, fileAtDepth(d), 15.7, 0.0, 0.0, 1e-6);
  EXPECT_NEAR(-fwd.torque, cfg.cutting_coefficient * torque, 0.05 * torque);
  EXPECT_GT(fwd.removed_volume, 0.0);
}

TEST(CanalShaping, CuttingWidensTheCanalToTheFileAndDebrisClearsBackwards) {
  CanalProfile profile(cone());
  CanalShaping shaping(profile, unbreakable());
  const FileSize f = straightFile();
  const Transform T = fileAtDepth(8e-3);
  const double v0 = shaping.volume();
  EXPECT_NEAR(v0, shaping.initialVolume(), 1e-18);
  // The cone's volume by hand: pi L (R^2 + R r + r^2) / 3.
  EXPECT_NEAR(v0, control::kPi * 12e-3 * (0.09e-6 + 0.3e-3 * 0.1e-3 + 0.01e-6) / 3.0, 1e-3 * v0);
  const double first = -shaping.step(f, T, 15.7, 0, 0, 1e-3).torque;
  double removed = 0, last = 0;
  for (int k = 0; k < 20000; ++k) {
    const CuttingOutput o = shaping.step(f, T, 15.7, 0, 0, 1e-3);
    removed += o.removed_volume;
    last = -o.torque;
  }
  EXPECT_NEAR(shaping.volume() - v0, removed, 1e-2 * removed);  // ring sums against frustums
  EXPECT_GT(removed, 0.0);
  EXPECT_LT(last, 0.5 * first);  // the canal now fits the file: little left to cut
  // Widened to the file where it was narrower, never beyond it; where the
  // canal was wider than the file it is unchanged.
  const CanalProfile original(cone());
  int widened = 0;
  for (int i = 1; i < CanalProfile::kSamples; ++i) {  // i = 0: the entrance rim, outside the stations
    const double z = i * profile.spacing();
    if (z > 8e-3) break;
    const double r0 = original.radiusSample(i), rf = f.radiusFromTip(8e-3 - z);
    EXPECT_LE(profile.radiusSample(i), std::fmax(r0, rf) + 1e-12) << z;
    if (rf > r0) {
      // Cut to the file, to within the model's resolution: one station
      // (0.25 mm) of the file's radius growth, kf * ds / 2.
      EXPECT_NEAR(profile.radiusSample(i), rf, 0.035 * 0.125e-3) << z;
      ++widened;
    } else {
      EXPECT_EQ(profile.radiusSample(i), r0) << z;
    }
  }
  EXPECT_GT(widened, 40);  // 4.4 mm of the 129-sample profile
  const double debris = shaping.debris();
  ASSERT_GT(debris, 0.0);
  for (int k = 0; k < 1000; ++k) shaping.step(f, T, -26.2, 0, 0, 1e-3);  // 1 s backwards
  EXPECT_NEAR(shaping.debris(), debris * std::exp(-1.0 / 0.3), 1e-3 * debris);
  EXPECT_FALSE(shaping.fractured());
  EXPECT_FALSE(shaping.ledge());
}

TEST(CanalShaping, FractureAndLedgeLatch) {
  {
    CanalProfile profile(cone());
    CanalShaping shaping(profile, CuttingConfig{});
    const FileSize& f = *findFileSize("F3");  // forced deep into a narrow cone: torsion beyond 24 mN·m
    const CuttingOutput o = shaping.step(f, fileAtDepth(11e-3), 15.7, 0, 0, 1e-6);
    EXPECT_GT(-o.torque, 24e-3);
    EXPECT_TRUE(shaping.fractured());
    const CuttingOutput after = shaping.step(f, fileAtDepth(1e-3), 15.7, 0, 0, 1e-3);
    EXPECT_EQ(after.radial_load, 0.0);  // the handpiece holds only the broken stump
    EXPECT_TRUE(shaping.fractured());
  }
  {
    CanalProfile profile(cone());
    CanalShaping shaping(profile, CuttingConfig{});
    const FileSize& f = *findFileSize("S1");
    for (int k = 0; k < 199; ++k) shaping.step(f, fileAtDepth(3e-3), 15.7, 0, 1.2, 1e-3);
    EXPECT_FALSE(shaping.ledge());
    shaping.step(f, fileAtDepth(3e-3), 15.7, 0, 1.2, 1e-3);  // 0.2 s of the tip digging sideways
    EXPECT_TRUE(shaping.ledge());
    shaping.step(f, fileAtDepth(3e-3), 15.7, 0, 0.0, 1e-3);
    EXPECT_TRUE(shaping.ledge());
  }
  {
    CanalProfile profile(cone());
    CanalShaping shaping(profile, unbreakable());  // forced to the apex, it would break first
    const FileSize& f = *findFileSize("S1");
    shaping.step(f, fileAtDepth(12.4e-3), 0, 0, 0, 1e-3);
    EXPECT_FALSE(shaping.ledge());
    shaping.step(f, fileAtDepth(12.6e-3), 0, 0, 0, 1e-3);  // past the apex by more than 0.5 mm
    EXPECT_TRUE(shaping.ledge());
    EXPECT_NEAR(shaping.deepestTip(), 12.6e-3, 1e-12);
  }
}

TEST(CanalShaping, ALedgesFloorStopsEveryTipAtItsStep) {
  // The straight 0.20/7 % file 3 mm deep in the cone touches no wall
  // (interference -0.2 + 0.0167 D + 0.0183 u mm at the station u from the
  // tip, negative inside the canal), so the floor is the only load: after
  // the ledge forms there, a handpiece fed 0.2 mm deeper compresses the
  // chain k and the floor k_f = k_wall * 0.1 mm in series.
  const FileSize f = straightFile();
  const double d0 = 3e-3, over = 0.2e-3, dt = 1e-3;
  for (const double k : {1e4, 0.0}) {
    CuttingConfig cfg;
    cfg.axial_stiffness = k;
    cfg.fracture_force = 1e9;  // rigid, 0.2 mm on the floor is 90 N
    const double k_floor = cfg.wall_stiffness * cfg.ledge_floor_length;
    ASSERT_NEAR(k_floor, 4.5e5, 1.0);
    CanalProfile profile(cone());
    CanalShaping shaping(profile, cfg);
    EXPECT_LT(shaping.ledgeFloorDepth(), 0.0);
    for (int i = 0; i < 200; ++i) shaping.step(f, fileAtDepth(d0), 15.7, 0, 1.2, dt);  // the tip digs sideways
    ASSERT_TRUE(shaping.ledge());
    EXPECT_NEAR(shaping.ledgeFloorDepth(), d0, 1e-12);
    // Above the step nothing touches the tip.
    EXPECT_EQ(shaping.step(f, fileAtDepth(d0 - 0.1e-3), 15.7, 0, 0, dt).ledge_floor_force, 0.0);
    CuttingOutput out;
    for (int i = 0; i <= 200; ++i) out = shaping.step(f, fileAtDepth(d0 + over * i / 200.0), 15.7, 1e-6 / dt, 0, dt);
    const double series = k > 0.0 ? k * k_floor / (k + k_floor) : k_floor;
    EXPECT_NEAR(out.ledge_floor_force, series * over, 1e-3 * series * over) << "k " << k;
    EXPECT_NEAR(out.axial_force, -out.ledge_floor_force, 1e-12);
    EXPECT_EQ(out.radial_load, 0.0);
    EXPECT_EQ(out.torque, 0.0);  // the floor turns nothing: the push without a torque
    if (k > 0.0) {
      EXPECT_NEAR(out.compression, out.ledge_floor_force / k, 1e-9);
    }
  }
  {
    // Past the apex is a ledge of the other kind: no step to rest on.
    CanalProfile profile(cone());
    CanalShaping shaping(profile, unbreakable());
    shaping.step(f, fileAtDepth(12.6e-3), 0, 0, 0, 1e-3);
    EXPECT_TRUE(shaping.ledge());
    EXPECT_LT(shaping.ledgeFloorDepth(), 0.0);
  }
  {
    // An injected ledge takes the tip's depth of the last step.
    CanalProfile profile(cone());
    CanalShaping shaping(profile, CuttingConfig{});
    shaping.step(f, fileAtDepth(2.5e-3), 15.7, 0, 0, 1e-3);
    shaping.formLedge();
    EXPECT_TRUE(shaping.ledge());
    EXPECT_NEAR(shaping.ledgeFloorDepth(), 2.5e-3, 1e-12);
  }
}

TEST(CanalShaping, TheWallYieldsAtItsHardness) {
  // Deep interference everywhere it engages: the radial load per length is
  // the yield load, so the total is q_yield times the engaged length.
  CanalProfile profile(cone());
  CuttingConfig cfg;
  cfg.fracture_torque = cfg.fracture_force = 1e9;
  CanalShaping shaping(profile, cfg);
  const FileSize& f = *findFileSize("F3");
  const CuttingOutput o = shaping.step(f, fileAtDepth(8e-3), 0.0, 0.0, 0.0, 1e-3);
  ASSERT_GT(o.engaged_length, 1e-3);
  EXPECT_NEAR(o.radial_load, cfg.wall_yield_load * o.engaged_length, 0.05 * o.radial_load);
  // Elastic law for comparison: far more.
  CanalProfile profile2(cone());
  CanalShaping elastic(profile2, unbreakable());
  EXPECT_GT(elastic.step(f, fileAtDepth(8e-3), 0.0, 0.0, 0.0, 1e-3).radial_load, 5 * o.radial_load);
}

TEST(CanalShaping, TheChainCarriesTheLateralContactsFrictionToo) {
  // The file 1 mm deep, where it touches nothing it cuts (the canal is
  // wider), pressed sideways against the wall with N = 10 N summed over its
  // lateral contacts (mu = 0.3, at 0.2 mm radius): only that contact holds it.
  CuttingConfig cfg;
  cfg.fracture_torque = cfg.fracture_force = 1e9;
  const double k = cfg.axial_stiffness, v = 1e-3, dt = 1e-4, d0 = 1e-3;
  SideContact side;
  side.normal = 10.0;
  side.radius = 0.2e-3;
  side.friction = 0.3;
  const FileSize f = straightFile();
  {
    // Not turning, fed at 1 mm/s for 10 ms: the friction (3 N) holds the
    // whole feed, so the compression grows by the feed v t, the engaged file
    // barely slides, and the push grows by k v t instead of jumping to 3 N.
    CanalProfile profile(cone());
    CanalShaping shaping(profile, cfg);
    const CuttingOutput first = shaping.step(f, fileAtDepth(d0 + v * dt), 0.0, v, 0.0, dt, side);
    EXPECT_EQ(first.radial_load, 0.0);
    CuttingOutput out = first;
    const int n = 100;
    for (int i = 2; i <= n; ++i) out = shaping.step(f, fileAtDepth(d0 + v * i * dt), 0.0, v, 0.0, dt, side);
    const double fed = v * (n - 1) * dt;
    ASSERT_LT(k * fed, 0.2 * side.friction * side.normal);
    EXPECT_NEAR(out.compression - first.compression, fed, 0.05 * fed);
    EXPECT_LT(std::fabs(out.engaged_velocity), 0.05 * v);
  }
  {
    // Turning at 150 rpm the wall slides round the file at omega r, and its
    // axial share is a damper: in the steady state k d = mu N v / |(v, omega r)|
    // with the engaged file sliding at the feed.
    CanalProfile profile(cone());
    CanalShaping shaping(profile, cfg);
    const double omega = 150.0 * 2.0 * control::kPi / 60.0;
    CuttingOutput out;
    const int n = 20000;  // 2 s: many times the chain's time constant
    for (int i = 1; i <= n; ++i) out = shaping.step(f, fileAtDepth(d0 + v * i * dt), omega, v, 0.0, dt, side);
    const double c = std::sqrt(std::pow(omega * side.radius, 2) + 1e-8);
    EXPECT_NEAR(k * out.compression, side.friction * side.normal * v / std::hypot(v, c), 1e-3);
    EXPECT_NEAR(out.engaged_velocity, v, 1e-3 * v);
  }
}

TEST(CanalShaping, TheTwoTermBalanceMeetsTheClosedFormWithoutALateralContact) {
  // The balance with the lateral contact's term, solved on the sliding
  // speed, against the closed-form one of the cutting engagement alone (on
  // the g interval): with a lateral contact of 1e-12 N the two agree.
  CuttingConfig cfg;
  cfg.fracture_torque = cfg.fracture_force = 1e9;
  const FileSize f = straightFile();
  SideContact tiny;
  tiny.normal = 1e-12;
  tiny.radius = 0.2e-3;
  tiny.friction = 0.3;
  CanalProfile p1(cone()), p2(cone());
  CanalShaping alone(p1, cfg), both(p2, cfg);
  const double dt = 1e-3, d0 = 8e-3;
  for (double omega : {0.0, 2.0, 15.7}) {
    for (int i = 1; i <= 200; ++i) {
      const double v = (i < 100 ? 1e-3 : -2e-3);
      const double d = d0 + 1e-6 * i;
      const CuttingOutput a = alone.step(f, fileAtDepth(d), omega, v, 0.0, dt);
      const CuttingOutput b = both.step(f, fileAtDepth(d), omega, v, 0.0, dt, tiny);
      ASSERT_NEAR(b.compression, a.compression, 1e-9) << "omega " << omega << " step " << i;
    }
  }
}

TEST(CanalShaping, TheFeedChainsComplianceSoftensAStuckFile) {
  // A file that does not turn, held by wall friction (the wall at its yield
  // load), fed at 1 mm/s for 10 ms. Rigid, the wall's push jumps at once by
  // the full friction mu * Fr; with the chain's stiffness k the engaged part
  // sticks (it creeps only at the friction's regularisation), so the
  // compression grows by the feed v t and the push by k v t.
  CuttingConfig rigid_cfg, soft_cfg;
  rigid_cfg.fracture_torque = rigid_cfg.fracture_force = 1e9;
  rigid_cfg.axial_stiffness = 0.0;
  soft_cfg = rigid_cfg;
  soft_cfg.axial_stiffness = 1e4;
  CanalProfile rigid_profile(cone()), soft_profile(cone());
  CanalShaping rigid(rigid_profile, rigid_cfg), soft(soft_profile, soft_cfg);
  const FileSize f = straightFile();
  const double v = 1e-3, dt = 1e-4, d0 = 8e-3;
  const CuttingOutput still = rigid.step(f, fileAtDepth(d0), 0.0, 0.0, 0.0, dt);
  const double mu_fr = rigid_cfg.rub_friction * still.radial_load;
  const CuttingOutput rigid_push = rigid.step(f, fileAtDepth(d0 + v * dt), 0.0, v, 0.0, dt);
  EXPECT_NEAR(-rigid_push.axial_force - (-still.axial_force), mu_fr * v / std::hypot(v, 1e-4), 0.02 * mu_fr);
  // The compliant chain.
  const int n = 100;
  const CuttingOutput first = soft.step(f, fileAtDepth(d0 + v * dt), 0.0, v, 0.0, dt);
  CuttingOutput out = first;
  for (int i = 2; i <= n; ++i) out = soft.step(f, fileAtDepth(d0 + v * i * dt), 0.0, v, 0.0, dt);
  const double fed = v * (n - 1) * dt;
  ASSERT_LT(soft_cfg.axial_stiffness * fed, 0.2 * mu_fr);  // the friction holds the whole feed
  EXPECT_NEAR(out.compression - first.compression, fed, 0.05 * fed);
  EXPECT_NEAR(-out.axial_force - (-first.axial_force), soft_cfg.axial_stiffness * fed,
              0.05 * soft_cfg.axial_stiffness * fed);
}
