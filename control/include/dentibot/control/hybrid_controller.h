// The 6-DoF hybrid position/force controller of SPEC 7, as pure functions of
// (parameters, scheme, measurements/references, state) -> twist command.
//
// Conventions (all in {F}, about its origin):
// - wrench_F: the contact wrench applied TO the file by its surroundings
//   (gravity-compensated sensor reading moved to {F}).
// - xi_s = -wrench_F: the load the file applies to the tissue, the quantity
//   the published equations use; xi_d is its desired value (0.4 N along +z
//   during insertion: the file presses into the canal).
// - Outer loop (period T_outer):
//     delta     = fileDeflection(xi_s)                 (schemes b, c)
//     xi_com    = xi_s + [k_f delta_x, k_f delta_y, 0, 0, 0, 0]
//     p_adm     = C_adm(z) deadband(xi_d - xi_com)     (admittance_filter.h)
//   p_adm is the compliant displacement of the file in {F}: a load pushing
//   the tissue along +x moves the file along -x.
// - Inner loop (period T_inner), scheme (c): the file must move by the pose
//   error e between the measured and the recorded tooth pose in {F}, plus p_adm:
//     R_c = R_F_P R_F_Pd^T,  e = [t_F_P - R_c t_F_Pd ; rotvec(R_c)] + p_adm
//     twist_F = C_PD(z) e  (+ the tooth's own twist, with tooth_feedforward)
//   Schemes (a) and (b) have no PTM: twist_F = dp_adm/dt (the admittance
//   velocity), which is also HRC mode.
// The returned twist is of the origin of {F}, components in {F}; joint
// velocities follow from twist_mapping.h.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/control/admittance_filter.h"
#include "dentibot/control/file_flexibility.h"
#include "dentibot/control/pd_controller.h"

namespace dentibot::control {

enum class ControlScheme : std::uint8_t {
  kAdmittanceOnly = 0,         // (a), also HRC mode
  kAdmittanceFlexibility = 1,  // (b)
  kHybrid = 2,                 // (c)
};
const char* toString(ControlScheme scheme);

struct ControlParameters {
  std::array<PdAxisGains, 6> pd;
  std::array<AdmittanceAxisParams, 6> admittance;
  double k_f_x;  // N/m
  double k_f_y;  // N/m
  FileFlexibilityParams flexibility;
  double inner_period;  // s
  double outer_period;  // s
  // Continuous dead-band on the admittance input (xi_d - xi_com), per axis:
  // |e| below it gives 0, above it e - sign(e) * band. Keeps the pure
  // integrator of the mass-damper from drifting on sensor noise and
  // calibration residue in free air (our choice, docs/control-gains.md).
  Vec6 admittance_deadband;  // N (x, y, z), N*m (phi, psi, theta)
  // Scheme (c) with no insertion force asked (xi_d,z <= 0): the z
  // admittance never takes the file deeper than the deepest point the force
  // loop had fed it to (0: the recorded pose). The PD loop tracks the tooth
  // along z, so the admittance has nothing to follow towards the apex; what
  // pulls the file that way is wall friction against the loop's own motion,
  // and the mass-damper would keep every such pull as depth
  // (docs/control-gains.md). Our choice; false: the published filter.
  bool apical_hold = true;
  // Scheme (c): the estimated velocity of the tooth (InnerLoopInputs) added
  // to the PD's twist, so the file moves with the jaw instead of trailing it
  // by v / k_p. Off (the published PD alone): the velocity comes from the
  // PTM, whose faults it would then integrate into the arm's motion; a
  // stuck string sees the arm's own motion as the jaw's and the feedforward
  // follows it (docs/control-gains.md has the measurements).
  bool tooth_feedforward = false;
  // Scheme (c), the step where a feed force stops being asked (the
  // procedure's Reverse and Disengage): the z admittance's position drops by
  // the inner loop's remaining z error, once. While feeding, the P loop
  // trails the admittance by v_feed / k_p (0.2 mm at 1 mm/s), so the file
  // would go on into the canal by that much after the feed had stopped, as
  // the drive reverses (docs/control-gains.md). Our choice; false: the
  // published loop, which closes that lag.
  bool stop_feed_at_file = true;

  // SPEC 7 gains in SI units (docs/control-gains.md): k_f 0.8 N/mm = 800 N/m.
  static ControlParameters published();
};

struct OuterLoopInputs {
  Wrench wrench_F;  // contact wrench on the file
  Vec6 xi_d = Vec6::Zero();  // desired load [N, N*m]
  // Feed speed limit on the z admittance towards the apex (m/s, <= 0: none):
  // the procedure's bound on how fast the force loop may advance the file.
  double feed_speed_limit = 0.0;
  // And away from it (m/s, <= 0: none): with the file held in the canal the
  // axial contact is stiff, and the published z admittance (0.04 m/s per N)
  // would turn a newton into a lunge of centimetres per second either way.
  double retract_speed_limit = 0.0;
  // No further advance along +z at all (the tip at the working length).
  bool feed_stop = false;
};

struct OuterLoopOutput {
  Vec6 p_adm = Vec6::Zero();  // m, rad
  Vec6 v_adm = Vec6::Zero();  // m/s, rad/s
  Vec6 xi_com = Vec6::Zero();
  FileDeflection deflection;
};

struct InnerLoopInputs {
  Transform T_F_P;          // measured tooth pose in {F}
  Transform T_F_P_desired;  // recorded when leaving Idle
  // The tooth's estimated rigid motion, taken at the origin of {F}, in {F}:
  // the twist that would keep the file still relative to the tooth.
  Twist tooth_twist_F;
};

struct HybridState {
  std::array<AdmittanceAxisState, 6> admittance{};
  PdState pd;
  OuterLoopOutput outer;
  Vec6 last_error = Vec6::Zero();  // the inner-loop error e of the last step
  double deepest_feed = 0.0;       // m, the largest p_adm,z reached while a feed force was asked
  bool feeding = false;            // the last outer step asked a feed force (xi_d,z > 0)
};

void resetHybridState(HybridState& state);

OuterLoopOutput outerLoopStep(const ControlParameters& params, ControlScheme scheme, const OuterLoopInputs& in,
                              HybridState& state);

// Pose error (without p_adm) between measured and desired tooth pose, in {F}.
Vec6 toothPoseError(const Transform& T_F_P, const Transform& T_F_P_desired);

// The tooth's rigid motion (v_G of the origin of {P}, w_G, both in {G})
// taken at the origin of {F} and put in {F}'s components:
//   v_F = R_G_F^T (v_G + w_G x (t_G_F - t_G_P)),   w_F = R_G_F^T w_G.
Twist toothTwistInFile(const Transform& T_G_F, const Transform& T_G_P, const Vec3& v_G, const Vec3& w_G);

Twist innerLoopStep(const ControlParameters& params, ControlScheme scheme, const InnerLoopInputs& in,
                    HybridState& state);

}  // namespace dentibot::control
