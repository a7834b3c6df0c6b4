#include "dentibot/control/hybrid_controller.h"

#include <cmath>

namespace dentibot::control {

const char* toString(ControlScheme scheme) {
  switch (scheme) {
    case ControlScheme::kAdmittanceOnly: return "a";
    case ControlScheme::kAdmittanceFlexibility: return "b";
    case ControlScheme::kHybrid: return "c";
  }
  return "?";
}

ControlParameters ControlParameters::published() {
  ControlParameters p;
  p.pd = {{{5.0, 0.0015}, {5.0, 0.0015}, {5.0, 0.0015}, {1.5, 0.0005}, {1.5, 0.0005}, {1.5, 0.0005}}};
  p.admittance = {{{0.4, 40.0, 0.8},
                   {0.4, 40.0, 0.8},
                   {0.4, 40.0, 1.6},
                   {0.001157, 0.1157, 1.6},
                   {0.001633, 0.1633, 1.6},
                   {0.001208, 0.1208, 0.0}}};
  p.k_f_x = 800.0;
  p.k_f_y = 800.0;
  p.flexibility = FileFlexibilityParams{};
  p.inner_period = 0.01;
  p.outer_period = 0.05;
  p.admittance_deadband << 0.02, 0.02, 0.02, 2e-3, 2e-3, 2e-3;
  return p;
}

void resetHybridState(HybridState& state) { state = HybridState{}; }

OuterLoopOutput outerLoopStep(const ControlParameters& params, ControlScheme scheme, const OuterLoopInputs& in,
                              HybridState& state) {
  const Vec6 xi_s = -in.wrench_F.vector();
  Vec6 xi_com = xi_s;
  OuterLoopOutput out;
  if (scheme != ControlScheme::kAdmittanceOnly) {
    out.deflection = fileDeflection(params.flexibility, Wrench::fromVector(xi_s));
    xi_com[0] += params.k_f_x * out.deflection.delta_x;
    xi_com[1] += params.k_f_y * out.deflection.delta_y;
  }
  Vec6 e = in.xi_d - xi_com;
  for (int i = 0; i < 6; ++i) {
    const double band = params.admittance_deadband[i];
    e[i] = e[i] > band ? e[i] - band : (e[i] < -band ? e[i] + band : 0.0);
  }
  for (std::size_t i = 0; i < 6; ++i) {
    const AdmittanceAxisState before = state.admittance[i];
    state.admittance[i] =
        admittanceAxisStep(params.admittance[i], params.outer_period, e[static_cast<int>(i)], state.admittance[i]);
    // Bounded feed towards the apex (+z) and, when asked, bounded retraction.
    // The velocity is held at the limit and the position follows it.
    if (i == 2 && in.feed_speed_limit > 0.0 && state.admittance[i].v > in.feed_speed_limit) {
      state.admittance[i].v = in.feed_speed_limit;
      state.admittance[i].p = before.p + state.admittance[i].v * params.outer_period;
    }
    if (i == 2 && in.feed_stop && state.admittance[i].v > 0.0) {
      state.admittance[i].v = 0.0;
      state.admittance[i].p = before.p;
    }
    if (i == 2 && in.retract_speed_limit > 0.0 && state.admittance[i].v < -in.retract_speed_limit) {
      state.admittance[i].v = -in.retract_speed_limit;
      state.admittance[i].p = before.p + state.admittance[i].v * params.outer_period;
    }
    // No deeper than the force loop had fed the file, unless a feed is asked.
    if (i == 2 && in.xi_d[2] > 0.0) state.deepest_feed = std::fmax(state.deepest_feed, state.admittance[i].p);
    if (i == 2 && params.apical_hold && scheme == ControlScheme::kHybrid && !(in.xi_d[2] > 0.0) &&
        state.admittance[i].p > state.deepest_feed) {
      state.admittance[i].p = std::fmax(before.p, state.deepest_feed);
      state.admittance[i].v = std::fmin(state.admittance[i].v, 0.0);
    }
    // The feed stops where the file is, not where the command had run ahead
    // of it: the inner loop's remaining z error (the P loop's lag behind the
    // feed, v / k_p) is dropped once, with the PD's memory of it (no
    // derivative kick), and the hold starts from there.
    if (i == 2 && params.stop_feed_at_file && scheme == ControlScheme::kHybrid && state.feeding &&
        !(in.xi_d[2] > 0.0) && state.last_error[2] > 0.0) {
      const double lag = state.last_error[2];
      state.admittance[i].p -= lag;
      state.admittance[i].v = std::fmin(state.admittance[i].v, 0.0);
      state.deepest_feed = std::fmin(state.deepest_feed, state.admittance[i].p);
      state.pd.e_prev[2] -= lag;
      state.last_error[2] = 0.0;
    }
    if (i == 2) state.feeding = in.xi_d[2] > 0.0;
    out.p_adm[static_cast<int>(i)] = state.admittance[i].p;
    out.v_adm[static_cast<int>(i)] = state.admittance[i].v;
  }
  out.xi_com = xi_com;
  state.outer = out;
  return out;
}

Vec6 toothPoseError(const Transform& T_F_P, const Transform& T_F_P_desired) {
  const Mat3 R_c = T_F_P.R * T_F_P_desired.R.transpose();
  Vec6 e;
  e << T_F_P.t - R_c * T_F_P_desired.t, rotationVector(R_c);
  return e;
}

Twist toothTwistInFile(const Transform& T_G_F, const Transform& T_G_P, const Vec3& v_G, const Vec3& w_G) {
  Twist out;
  out.v = T_G_F.R.transpose() * (v_G + w_G.cross(T_G_F.t - T_G_P.t));
  out.w = T_G_F.R.transpose() * w_G;
  return out;
}

Twist innerLoopStep(const ControlParameters& params, ControlScheme scheme, const InnerLoopInputs& in,
                    HybridState& state) {
  if (scheme != ControlScheme::kHybrid) {
    state.last_error.setZero();
    return Twist::fromVector(state.outer.v_adm);
  }
  const Vec6 e = toothPoseError(in.T_F_P, in.T_F_P_desired) + state.outer.p_adm;
  state.last_error = e;
  Vec6 twist = pdStep(params.pd, params.inner_period, e, state.pd);
  if (params.tooth_feedforward) twist += in.tooth_twist_F.vector();
  return Twist::fromVector(twist);
}

}  // namespace dentibot::control
