// Canal model and file contact against hand-derived values: the polynomial
// path and its arc length, and a wall contact that must reproduce the
// cantilever's force, direction and deflection.
#include <gtest/gtest.h>

#include <cmath>

#include "dentibot/sim/file_contact.h"

using namespace dentibot;
using namespace dentibot::sim;
using control::Transform;
using control::Vec3;

namespace {
CanalModel straightCanal(double radius_mm) {
  CanalModel m{};
  m.name[0] = 'S';
  m.length_mm = 12.0;
  m.entrance_radius_mm = radius_mm;
  m.apex_radius_mm = radius_mm;
  return m;
}
}  // namespace

TEST(CanalModel, PathAndArcLength) {
  CanalModel m = straightCanal(0.5);
  m.g = {0, 0, 0, 0, 0, 0.1, 0};  // x = 0.1 z (mm): a straight slanted path
  EXPECT_NEAR(m.centre(0.010).x(), 0.001, 1e-15);
  EXPECT_NEAR(m.arcLengthTo(0.010), 0.010 * std::sqrt(1.01), 1e-12);
  EXPECT_NEAR(m.depthAtArcLength(0.012), 0.012 / std::sqrt(1.01), 1e-12);
  const CanalModel* a1 = findCanalModel("A1");
  ASSERT_NE(a1, nullptr);
  EXPECT_NEAR(a1->arcLengthTo(a1->apexDepth()), 0.0107, 1e-9);
  EXPECT_EQ(canalModelCount(), 11);
  CanalModel parsed;
  ASSERT_TRUE(parseCanalModel("X9 11.0 0.6 0.2  0 0 0 0 0.01 0 0  0 0 0 0 0 0 0", parsed));
  EXPECT_STREQ(parsed.name, "X9");
  EXPECT_NEAR(parsed.centre(0.002).x(), 0.01 * 4 * 1e-3, 1e-15);
  EXPECT_FALSE(parseCanalModel("X9 11.0 0.6", parsed));
}

TEST(FileContact, CentredFileInAStraightCanalFeelsNothing) {
  const CanalProfile canal(straightCanal(0.75));
  const EndoFile file;
  // File axis on the canal axis, tip 6 mm deep: {F} origin 10 mm above the entrance.
  const Transform T_P_F = Transform::fromParts(control::Mat3::Identity(), Vec3(0, 0, 0.006 - 0.016));
  const FileContact c = fileCanalContact(canal, file, T_P_F);
  EXPECT_EQ(c.stations_in_contact, 0);
  EXPECT_EQ(c.wrench_F.f.norm(), 0.0);
}

TEST(FileContact, TipAgainstTheWallIsTheCantileverForce) {
  // Only the tip station inside the canal (1 mm deep): a single contact at
  // s = 16 mm, L = 16 + 5 mm from the chuck. Shift the file by x0 so the tip
  // penetrates the wall by delta: the wall pushes it back with
  // F = 3 E I delta / L^3 along -x, the moment about {F} is l x F, and the
  // tip deflection is -delta.
  const double r_canal = 0.5e-3;
  const CanalProfile canal(straightCanal(r_canal * 1e3));
  const EndoFile file;
  const double l = file.working_length, delta = 0.1e-3;
  const double x0 = r_canal - file.radiusAt(l) + delta;
  const Transform T_P_F = Transform::fromParts(control::Mat3::Identity(), Vec3(x0, 0, 0.001 - l));
  const FileContact c = fileCanalContact(canal, file, T_P_F);
  ASSERT_EQ(c.stations_in_contact, 1);
  const double d = file.bending_diameter;
  const double EI = file.youngs_modulus * control::kPi * std::pow(d, 4) / 64.0;
  const double L = l + file.neck_length;
  const double F = 3 * EI * delta / (L * L * L);
  EXPECT_NEAR(c.wrench_F.f.x(), -F, 1e-9);
  EXPECT_NEAR(c.wrench_F.f.y(), 0.0, 1e-15);
  EXPECT_NEAR(c.wrench_F.tau.y(), -l * F, 1e-12);  // (0,0,l) x (-F,0,0) = (0, -lF, 0)
  EXPECT_NEAR(c.tip_deflection_F.x(), -delta, 1e-9);
  // The flexibility model of SPEC 6 reads back the same deflection from this
  // wrench: lever tau_y / f_x = l.
  EXPECT_NEAR(c.wrench_F.tau.y() / c.wrench_F.f.x(), l, 1e-12);
}

TEST(CanalModel, InsertionDepthAlongThePath) {
  // A straight slanted path x = 0.1 z (mm): arc length z * sqrt(1.01).
  CanalModel m = straightCanal(0.5);
  m.g = {0, 0, 0, 0, 0, 0.1, 0};
  const double z = 4e-3;
  EXPECT_NEAR(control::insertionDepth(m, m.centre(z)), z * std::sqrt(1.01), 1e-12);
  EXPECT_NEAR(control::insertionDepth(m, Vec3(0, 0, -1.5e-3)), -1.5e-3, 1e-15);  // above the entrance
  EXPECT_NEAR(control::insertionDepth(m, Vec3(0, 0, 20e-3)), 12e-3, 1e-15);      // past the apex: the length
}
