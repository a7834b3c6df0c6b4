// Hybrid controller: the three schemes, signs and magnitudes worked out by
// hand from the SPEC 7 equations with the published gains in SI units.
#include <gtest/gtest.h>

#include "dentibot/control/hybrid_controller.h"

using namespace dentibot::control;

namespace {
// The SPEC 7 equations as published: without the input dead-band (tested on its own below).
const ControlParameters kP = [] {
  ControlParameters p = ControlParameters::published();
  p.admittance_deadband.setZero();
  return p;
}();

// Runs the outer loop to steady state with a constant wrench.
OuterLoopOutput settle(ControlScheme scheme, const Wrench& w, const Vec6& xi_d, HybridState& s) {
  OuterLoopOutput out;
  for (int k = 0; k < 200; ++k) out = outerLoopStep(kP, scheme, OuterLoopInputs{w, xi_d}, s);
  return out;
}
}  // namespace

TEST(PdController, ProportionalThenDerivative) {
  std::array<PdAxisGains, 6> g;
  g.fill(PdAxisGains{5.0, 0.0015});
  PdState s;
  Vec6 e = Vec6::Zero();
  e[0] = 0.001;
  Vec6 u = pdStep(g, 0.01, e, s);
  EXPECT_NEAR(u[0], 0.005, 1e-15);  // no derivative on the first step
  e[0] = 0.002;
  u = pdStep(g, 0.01, e, s);
  EXPECT_NEAR(u[0], 5.0 * 0.002 + 0.0015 * 0.001 / 0.01, 1e-15);
}

TEST(HybridController, SchemeAComplianceMovesAwayFromTheWall) {
  // The wall pushes the file along +x with 0.2 N (no lever: the moment is
  // zero). Scheme (a): twist = admittance velocity, k_a F / b_a = 0.8*0.2/40 = 4 mm/s along +x.
  HybridState s;
  const Wrench w{Vec3(0.2, 0, 0), Vec3::Zero()};
  settle(ControlScheme::kAdmittanceOnly, w, Vec6::Zero(), s);
  const Twist t = innerLoopStep(kP, ControlScheme::kAdmittanceOnly, InnerLoopInputs{}, s);
  EXPECT_NEAR(t.v.x(), 0.004, 1e-12);
  EXPECT_NEAR(t.v.y(), 0.0, 1e-15);
  EXPECT_NEAR(t.w.norm(), 0.0, 1e-15);
}

TEST(HybridController, SchemeBAddsTheDeflectionEquivalentForce) {
  // 0.2 N at the tip (lever 16 mm, 21 mm from the chuck): delta = F L^3/(3EI)
  // = 2 * 0.606557 mm; xi_com = 0.2 + 800 * 1.2131143e-3 = 1.170491 N;
  // v = 0.8 * xi_com / 40.
  HybridState s;
  const Wrench w{Vec3(0.2, 0, 0), Vec3(0, 0.2 * 0.016, 0)};
  const OuterLoopOutput o = settle(ControlScheme::kAdmittanceFlexibility, w, Vec6::Zero(), s);
  EXPECT_NEAR(o.deflection.delta_x, -1.2131143e-3, 1e-8);  // deflection of the load -w, i.e. along -x
  const Twist t = innerLoopStep(kP, ControlScheme::kAdmittanceFlexibility, InnerLoopInputs{}, s);
  EXPECT_NEAR(t.v.x(), 0.8 * (0.2 + 800 * 1.2131143e-3) / 40.0, 1e-8);
  // Scheme (a) with the same wrench: the lever's moment turns the file about
  // y as well, but x only sees the 0.2 N.
  HybridState sa;
  settle(ControlScheme::kAdmittanceOnly, w, Vec6::Zero(), sa);
  EXPECT_NEAR(innerLoopStep(kP, ControlScheme::kAdmittanceOnly, InnerLoopInputs{}, sa).v.x(), 0.004, 1e-12);
}

TEST(HybridController, FileSpinIsNotForceControlled) {
  HybridState s;
  const OuterLoopOutput o = settle(ControlScheme::kHybrid, Wrench{Vec3::Zero(), Vec3(0, 0, 0.008)}, Vec6::Zero(), s);
  EXPECT_EQ(o.p_adm[5], 0.0);
  EXPECT_EQ(o.v_adm[5], 0.0);
}

TEST(HybridController, SchemeCTracksTranslation) {
  // Tooth 1 mm further along +x in {F} than recorded: the file must move +x,
  // twist = k_p * 1 mm = 5 mm/s on the first step.
  HybridState s;
  outerLoopStep(kP, ControlScheme::kHybrid, OuterLoopInputs{}, s);
  InnerLoopInputs in;
  in.T_F_P_desired = Transform::fromParts(rotX(0.1), Vec3(0.0, 0.0, 0.018));
  in.T_F_P = in.T_F_P_desired;
  in.T_F_P.t.x() += 0.001;
  const Twist t = innerLoopStep(kP, ControlScheme::kHybrid, in, s);
  EXPECT_NEAR(t.v.x(), 0.005, 1e-12);
  EXPECT_NEAR(t.v.y(), 0.0, 1e-12);
  EXPECT_NEAR(t.v.z(), 0.0, 1e-12);
  EXPECT_NEAR(t.w.norm(), 0.0, 1e-12);
}

TEST(HybridController, SchemeCTracksRotationAboutTheTooth) {
  // The patient turns by 0.01 rad about x of {F} about the origin of {F}:
  // T_F_P = Rx(0.01) * T_F_Pd. The file must turn by the same rotation: the
  // translation part of the error is exactly zero and w = k_p * 0.01.
  HybridState s;
  outerLoopStep(kP, ControlScheme::kHybrid, OuterLoopInputs{}, s);
  InnerLoopInputs in;
  in.T_F_P_desired = Transform::fromParts(Mat3::Identity(), Vec3(0.001, 0.0, 0.018));
  in.T_F_P = Transform::fromParts(rotX(0.01), Vec3::Zero()) * in.T_F_P_desired;
  const Twist t = innerLoopStep(kP, ControlScheme::kHybrid, in, s);
  EXPECT_NEAR(t.v.norm(), 0.0, 1e-15);
  EXPECT_NEAR(t.w.x(), 1.5 * 0.01, 1e-12);
  EXPECT_NEAR(t.w.y(), 0.0, 1e-15);
}

TEST(HybridController, InsertionForceDrivesTheFileIn) {
  // 0.4 N desired along +z and no contact: p_adm grows along +z and the PD
  // follows it, so the file moves into the canal.
  HybridState s;
  Vec6 xi_d = Vec6::Zero();
  xi_d[2] = 0.4;
  for (int k = 0; k < 4; ++k) outerLoopStep(kP, ControlScheme::kHybrid, OuterLoopInputs{Wrench{}, xi_d}, s);
  InnerLoopInputs in;
  const Twist t = innerLoopStep(kP, ControlScheme::kHybrid, in, s);
  EXPECT_GT(s.outer.p_adm[2], 0.0);
  EXPECT_NEAR(t.v.z(), 5.0 * s.outer.p_adm[2], 1e-12);
  // Contact at the desired load (the canal pushes back with 0.4 N): p_adm stops growing.
  const Wrench contact{Vec3(0, 0, -0.4), Vec3::Zero()};
  const OuterLoopOutput a = settle(ControlScheme::kHybrid, contact, xi_d, s);
  const OuterLoopOutput b = outerLoopStep(kP, ControlScheme::kHybrid, OuterLoopInputs{contact, xi_d}, s);
  EXPECT_NEAR(b.p_adm[2], a.p_adm[2], 1e-15);
}

TEST(HybridController, DeadbandRemovesNoiseAndShiftsLargerInputs) {
  const ControlParameters p = ControlParameters::published();
  // 0.015 N lateral, below the 0.02 N band: the file does not move.
  HybridState s;
  for (int k = 0; k < 200; ++k)
    outerLoopStep(p, ControlScheme::kAdmittanceOnly, OuterLoopInputs{Wrench{Vec3(0.015, 0, 0), Vec3::Zero()}, Vec6::Zero()}, s);
  EXPECT_EQ(s.outer.v_adm.norm(), 0.0);
  EXPECT_EQ(s.outer.p_adm.norm(), 0.0);
  // 0.2 N: the band is subtracted, v = 0.8 (0.2 - 0.02) / 40 = 3.6 mm/s.
  HybridState s2;
  for (int k = 0; k < 200; ++k)
    outerLoopStep(p, ControlScheme::kAdmittanceOnly, OuterLoopInputs{Wrench{Vec3(0.2, 0, 0), Vec3::Zero()}, Vec6::Zero()}, s2);
  EXPECT_NEAR(s2.outer.v_adm[0], 0.8 * 0.18 / 40.0, 1e-12);
  // Insertion: 0.4 N desired in free air drives at 1.6 (0.4 - 0.02) / 40.
  HybridState s3;
  Vec6 xi_d = Vec6::Zero();
  xi_d[2] = 0.4;
  for (int k = 0; k < 200; ++k) outerLoopStep(p, ControlScheme::kHybrid, OuterLoopInputs{Wrench{}, xi_d}, s3);
  EXPECT_NEAR(s3.outer.v_adm[2], 1.6 * 0.38 / 40.0, 1e-12);
}

TEST(HybridController, WithoutAFeedForceSchemeCNeverTakesTheFileDeeperThanItWasFed) {
  // The wall drags the file towards the apex with 0.5 N (+z on the file),
  // no insertion force asked. The published filter keeps the pull as depth:
  // v -> 1.6 * 0.5 / 40 = 20 mm/s along +z.
  const Wrench pull{Vec3(0, 0, 0.5), Vec3::Zero()};
  const Wrench push{Vec3(0, 0, -0.5), Vec3::Zero()};
  ControlParameters published = kP;
  published.apical_hold = false;
  HybridState s0;
  for (int k = 0; k < 200; ++k) outerLoopStep(published, ControlScheme::kHybrid, OuterLoopInputs{pull, Vec6::Zero()}, s0);
  EXPECT_NEAR(s0.outer.v_adm[2], 1.6 * 0.5 / 40.0, 1e-9);
  EXPECT_GT(s0.outer.p_adm[2], 0.1);
  // With the hold the file stays at the recorded depth under the pull ...
  HybridState s;
  for (int k = 0; k < 20; ++k) outerLoopStep(kP, ControlScheme::kHybrid, OuterLoopInputs{pull, Vec6::Zero()}, s);
  EXPECT_EQ(s.outer.p_adm[2], 0.0);
  EXPECT_EQ(s.outer.v_adm[2], 0.0);
  // ... yields to a push out of the canal as before ...
  for (int k = 0; k < 10; ++k) outerLoopStep(kP, ControlScheme::kHybrid, OuterLoopInputs{push, Vec6::Zero()}, s);
  EXPECT_LT(s.outer.p_adm[2], -1e-3);
  // ... and returns under a pull up to it, not beyond.
  for (int k = 0; k < 200; ++k) outerLoopStep(kP, ControlScheme::kHybrid, OuterLoopInputs{pull, Vec6::Zero()}, s);
  EXPECT_EQ(s.outer.p_adm[2], 0.0);
  // The other axes and the schemes without the PTM (whose z follows the
  // tooth by the admittance alone) are not held.
  HybridState a;
  for (int k = 0; k < 20; ++k) outerLoopStep(kP, ControlScheme::kAdmittanceOnly, OuterLoopInputs{pull, Vec6::Zero()}, a);
  EXPECT_GT(a.outer.p_adm[2], 1e-3);
}

TEST(HybridController, TheApicalHoldKeepsTheDepthTheFeedReached) {
  // 0.4 N asked in free air feeds the file in; the feed then stops (the
  // procedure's Reverse asks 0 N): a pull keeps the file where the feed had
  // taken it, a push backs it out.
  HybridState s;
  Vec6 feed = Vec6::Zero();
  feed[2] = 0.4;
  for (int k = 0; k < 10; ++k) outerLoopStep(kP, ControlScheme::kHybrid, OuterLoopInputs{Wrench{}, feed}, s);
  const double fed = s.outer.p_adm[2];
  EXPECT_GT(fed, 1e-3);
  EXPECT_EQ(s.deepest_feed, fed);
  // Under the pull the velocity the feed left decays, and the depth stays.
  const Wrench pull{Vec3(0, 0, 0.5), Vec3::Zero()};
  for (int k = 0; k < 20; ++k) outerLoopStep(kP, ControlScheme::kHybrid, OuterLoopInputs{pull, Vec6::Zero()}, s);
  EXPECT_EQ(s.outer.p_adm[2], fed);
  const Wrench push{Vec3(0, 0, -0.5), Vec3::Zero()};
  for (int k = 0; k < 5; ++k) outerLoopStep(kP, ControlScheme::kHybrid, OuterLoopInputs{push, Vec6::Zero()}, s);
  EXPECT_LT(s.outer.p_adm[2], fed);
  // A new feed goes deeper again.
  for (int k = 0; k < 40; ++k) outerLoopStep(kP, ControlScheme::kHybrid, OuterLoopInputs{Wrench{}, feed}, s);
  EXPECT_GT(s.outer.p_adm[2], fed);
  resetHybridState(s);
  EXPECT_EQ(s.deepest_feed, 0.0);
}

TEST(HybridController, ToothTwistInFileIsTheMotionOfTheToothsPointAtTheFile) {
  // A second formulation: move the tooth rigidly by (v dt, Exp(w dt)) about
  // its own origin in {G}, follow the point of the tooth that sits at the
  // origin of {F}, and differentiate by central differences.
  const Transform T_G_F = Transform::fromParts(rotationFromEuler(0.3, -0.5, 1.1), Vec3(0.21, -0.04, 0.33));
  const Transform T_G_P = Transform::fromParts(rotationFromEuler(-0.2, 0.4, 0.1), Vec3(0.20, -0.03, 0.345));
  const Vec3 v_G(0.0021, -0.0013, 0.0008);
  const Vec3 w_G(0.012, 0.004, -0.009);
  const Twist t = toothTwistInFile(T_G_F, T_G_P, v_G, w_G);
  const double h = 1e-3;
  auto moved = [&](double dt) {
    const Transform T_G_P_dt = Transform::fromParts(rotationFromVector(w_G * dt) * T_G_P.R, T_G_P.t + v_G * dt);
    return T_G_P_dt * T_G_P.inverse();  // the tooth's displacement in {G}
  };
  const Transform D_plus = moved(h), D_minus = moved(-h);
  const Vec3 v_fd_G = (D_plus.apply(T_G_F.t) - D_minus.apply(T_G_F.t)) / (2 * h);
  const Vec3 w_fd_G = rotationVector(D_plus.R * D_minus.R.transpose()) / (2 * h);
  EXPECT_LT((T_G_F.R * t.v - v_fd_G).norm(), 1e-9);
  EXPECT_LT((T_G_F.R * t.w - w_fd_G).norm(), 1e-9);
  // A tooth at rest gives no twist; a pure translation is seen unchanged in size.
  EXPECT_EQ(toothTwistInFile(T_G_F, T_G_P, Vec3::Zero(), Vec3::Zero()).vector().norm(), 0.0);
  EXPECT_NEAR(toothTwistInFile(T_G_F, T_G_P, v_G, Vec3::Zero()).v.norm(), v_G.norm(), 1e-15);
}

TEST(HybridController, TheToothFeedforwardRemovesTheInnerLoopsVelocityLag) {
  // The file integrates the commanded twist exactly (an ideal arm) while the
  // tooth translates at 2.5 mm/s along y of {G} and turns at 1 deg/s. The P
  // loop alone trails by v / k_p = 0.5 mm and w / k_p = 0.0116 rad; with the
  // tooth's twist added the file keeps its pose relative to the tooth.
  const double dt = kP.inner_period;
  const Vec3 v_G(0.0, 0.0025, 0.0);
  const Vec3 w_G(0.0, 0.0, 0.01745);
  for (const bool ff : {false, true}) {
    ControlParameters p = kP;
    p.tooth_feedforward = ff;
    HybridState s;
    outerLoopStep(p, ControlScheme::kHybrid, OuterLoopInputs{}, s);
    Transform T_G_F = Transform::fromParts(Mat3::Identity(), Vec3(0.2, 0.0, 0.3));
    Transform T_G_P = Transform::fromParts(Mat3::Identity(), Vec3(0.2, 0.0, 0.318));
    InnerLoopInputs in;
    in.T_F_P_desired = T_G_F.inverse() * T_G_P;
    Vec6 e = Vec6::Zero();
    for (int k = 0; k < 1000; ++k) {  // 10 s: twenty time constants
      in.T_F_P = T_G_F.inverse() * T_G_P;
      in.tooth_twist_F = toothTwistInFile(T_G_F, T_G_P, v_G, w_G);
      const Twist t = innerLoopStep(p, ControlScheme::kHybrid, in, s);
      e = s.last_error;
      // The file moves by its twist (about its own origin, components in {F}).
      T_G_F = Transform::fromParts(T_G_F.R * rotationFromVector(t.w * dt), T_G_F.t + T_G_F.R * t.v * dt);
      T_G_P = Transform::fromParts(rotationFromVector(w_G * dt) * T_G_P.R, T_G_P.t + v_G * dt);
    }
    if (ff) {
      EXPECT_LT(e.head<3>().norm(), 1e-5) << "the feedforward leaves a lag";
      EXPECT_LT(e.tail<3>().norm(), 1e-4);
    } else {
      // Translation: the tooth's speed at the file's origin, 18 mm from its
      // own, adds w x r = 0.01745 * 0.018 = 0.31 mm/s to the 2.5.
      EXPECT_NEAR(e.tail<3>().norm(), 0.01745 / 1.5, 0.02 * 0.01745 / 1.5);
      EXPECT_GT(e.head<3>().norm(), 0.9 * 0.0025 / 5.0);
    }
  }
}

TEST(HybridController, AFeedStopsWhereTheFileIsNotWhereTheCommandWas) {
  // The file trails the feed by 0.3 mm (the inner loop's z error); the feed
  // stops (xi_d,z = 0). The published loop keeps p_adm,z and so drives the
  // file 0.3 mm further in: the first twist is k_p * 0.3 mm = 1.5 mm/s.
  // With the stop at the file p_adm,z drops by the lag, once, and the z
  // twist is zero; the hold then keeps the file at that depth.
  for (const bool stop : {false, true}) {
    ControlParameters p = kP;
    p.stop_feed_at_file = stop;
    HybridState s;
    Vec6 feed = Vec6::Zero();
    feed[2] = 0.4;  // in free air: the admittance feeds at 1.6 * 0.4 / 40 = 16 mm/s
    for (int k = 0; k < 20; ++k) outerLoopStep(p, ControlScheme::kHybrid, OuterLoopInputs{Wrench{}, feed}, s);
    InnerLoopInputs in;
    in.T_F_P_desired = Transform::fromParts(Mat3::Identity(), Vec3(0.0, 0.0, 0.018));
    // The tooth seen 0.3 mm less deep than the admittance asks: e_z = 0.3 mm.
    in.T_F_P = in.T_F_P_desired;
    in.T_F_P.t.z() += 0.3e-3 - s.outer.p_adm[2];
    innerLoopStep(p, ControlScheme::kHybrid, in, s);
    ASSERT_NEAR(s.last_error[2], 0.3e-3, 1e-12);
    const double p_fed = s.outer.p_adm[2];
    outerLoopStep(p, ControlScheme::kHybrid, OuterLoopInputs{Wrench{}, Vec6::Zero()}, s);
    const Twist t = innerLoopStep(p, ControlScheme::kHybrid, in, s);
    if (stop) {
      EXPECT_NEAR(s.outer.p_adm[2], p_fed - 0.3e-3, 1e-12);
      EXPECT_NEAR(t.v.z(), 0.0, 1e-12);
      EXPECT_NEAR(s.deepest_feed, p_fed - 0.3e-3, 1e-12);
    } else {
      EXPECT_NEAR(s.outer.p_adm[2], p_fed, 1e-12);
      EXPECT_NEAR(t.v.z(), 5.0 * 0.3e-3, 1e-9);
    }
    // Once only: the next steps without a feed leave p_adm,z where it is.
    const double p_after = s.outer.p_adm[2];
    for (int k = 0; k < 5; ++k) {
      outerLoopStep(p, ControlScheme::kHybrid, OuterLoopInputs{Wrench{}, Vec6::Zero()}, s);
      innerLoopStep(p, ControlScheme::kHybrid, in, s);
    }
    EXPECT_NEAR(s.outer.p_adm[2], p_after, 1e-12);
  }
}
