// The rotary file cutting the canal wall: where the file is wider than the
// canal, the wall presses on it all around (the lateral contact of
// file_contact.h handles an off-centre file in a wider canal). This model
// gives, per plant step:
// - the radial load on each engaged station, q = min(k_wall * h, q_yield)
//   per unit length (h: the file's radius beyond the canal's; beyond the
//   wall's hardness it yields instead of pushing harder), whose axial component
//   (the wall's inclination dr_c/dz) pushes the file back, plus wall
//   friction opposing the surface's sliding velocity (axial feed and
//   circumferential omega * r_f): mostly axial when the file turns slowly or
//   stops, mostly torque when it turns at speed;
// - the cutting torque while rotating forward, tangential force mu_cut * q
//   at the file's radius (its sliding share), multiplied by (1 + debris): the debris grows with
//   the volume cut and is cleared while the file turns backwards, which
//   only rubs (mu_rub), so the torque drops after a reverse;
// - material removal (Archard): the canal's radius at an engaged depth grows
//   at k_wear * q * omega * r_f / (2 pi r_c), never beyond the file's radius;
// - fracture, latched: the axial torque or the apical force beyond
//   configurable thresholds above the S2 limits (3.9 N, 12 mN·m), or
//   injected (fracture(): a file that fails by fatigue below them);
// - a ledge, latched: the tip pressed into the wall sideways (lateral tip
//   force beyond ledge_force while cutting forward for ledge_time), or the
//   tip beyond the apex by more than over_instrumentation. The first kind
//   leaves a step in the wall at the tip's depth: from then on no file's tip
//   passes it, it rests on the step's floor (a unilateral spring, the wall's
//   stiffness over the tip's last ledge_floor_length) and the push the feed
//   puts on the file goes into the floor, which cuts nothing.
// The canal's current radius profile is the state; volumes come from it.
//
// All coefficients are our modelling choices (docs/file-model.md), not
// measurements. Units: m, N, N*m, rad/s, s.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/control/spatial.h"
#include "dentibot/sim/canal_model.h"
#include "dentibot/sim/file_contact.h"
#include "dentibot/sim/file_size.h"

namespace dentibot::sim {

struct CuttingConfig {
  double wall_stiffness = 4.5e9;        // N/m per m: radial, dentin (E ~ 18 GPa) / 4
  // The wall yields where the file's edges press harder than its hardness:
  // radial load per length at most H * w (dentin ~0.6 GPa over a 20 um edge land).
  double wall_yield_load = 0.6e9 * 20e-6;  // N/m
  double rub_friction = 0.3;            // axial friction without rotation, and backwards rubbing
  double cutting_coefficient = 1.0;     // tangential / radial force while cutting forward
  double wear_coefficient = 4e-10;      // m^2/N: area removed per unit load and sliding distance
  double debris_per_volume = 1.0 / 0.5e-9;  // per m^3: 0.5 mm^3 of chips doubles the torque
  double debris_clear_time = 0.3;       // s, time constant of clearing while turning backwards
  double fracture_torque = 24e-3;       // N*m: twice S2's 12 mN·m
  double fracture_force = 7.8;          // N: twice S2's 3.9 N
  double ledge_force = 1.0;             // N, lateral on the tip station
  double ledge_time = 0.2;              // s
  double over_instrumentation = 0.5e-3; // m past the apex
  // The ledge's floor presses on the tip's rounded, non-cutting end: the
  // wall's radial stiffness per length over this much of it (dentin 4.5e5
  // N/m, the resin blocks 7.5e4 N/m, both stiffer than the feed chain).
  double ledge_floor_length = 0.1e-3;   // m
  // The axial stiffness of the chain that feeds the file (arm, handpiece
  // chuck, the file itself), our estimate; 0: rigid. The engaged file then
  // lags the handpiece by the compression k^-1 * (wall push): where the wall
  // holds it by friction (the file stopping as it reverses), the push grows
  // at k times the feed instead of jumping to the friction limit.
  double axial_stiffness = 1e4;         // N/m
  // The wall's friction on the bent file's lateral contacts (file_contact.h)
  // carried by the same chain (Plant::step passes them to step()); false:
  // that friction reaches the handpiece rigidly, at the handpiece's own
  // sliding speed (docs/file-model.md, "One chain for both wall forces").
  bool chain_carries_side_friction = true;

  // The wall of the training blocks of SPEC 11.4 (acrylic and resin):
  // E ~ 3 GPa, hardness ~0.2 GPa; Archard's dimensional coefficient scales
  // with 1 / H, so the same load removes three times what it removes in
  // dentin. The defaults above are dentin's.
  static CuttingConfig resinBlock() {
    CuttingConfig c;
    c.wall_stiffness = 3e9 / 4.0;
    c.wall_yield_load = 0.2e9 * 20e-6;
    c.wear_coefficient = 3.0 * 4e-10;
    return c;
  }
};

struct CuttingOutput {
  double axial_force = 0.0;   // N on the file along +z of {F} (negative: pushed back)
  double torque = 0.0;        // N*m on the file about +z of {F} (opposes the rotation)
  double radial_load = 0.0;   // N, sum over the engaged stations
  double engaged_length = 0.0;  // m
  double removed_volume = 0.0;  // m^3 this step
  double compression = 0.0;     // m, the engaged file behind the handpiece's feed (+: pushed back)
  double engaged_velocity = 0.0;  // m/s, the engaged file's axial speed in the canal this step
  double ledge_floor_force = 0.0;  // N, the ledge's floor on the tip (>= 0, part of axial_force)
};

// The wall's lateral contact on the bent file (file_contact.h): its normal
// forces summed, their load-weighted radius, the friction coefficient.
struct SideContact {
  double normal = 0.0, radius = 0.0, friction = 0.0;
};

// Works on the canal's radius profile, which the lateral contact reads too.
class CanalShaping {
 public:
  static constexpr int kStations = 64;  // along the file's working part

  CanalShaping(CanalProfile& profile, const CuttingConfig& config = {});

  // One step: the file (size) at T_P_F (its {F} in the tooth frame), turning
  // at omega (rad/s, + cutting direction), sliding axially at v_axial (m/s,
  // + towards the apex), lateral tip force from the wall contact (N).
  // side: the wall's lateral contact on the bent file; its friction goes
  // through the same feed chain.
  CuttingOutput step(const FileSize& file, const control::Transform& T_P_F, double omega, double v_axial,
                     double tip_lateral_force, double dt, const SideContact& side = {});

  double volume() const;  // current canal volume to the apex, m^3
  double initialVolume() const { return initial_volume_; }
  double debris() const { return debris_; }
  bool fractured() const { return fractured_; }
  // The file breaks now, whatever its load (cyclic fatigue): from the next
  // step the fragment stays behind and cuts nothing.
  void fracture() { fractured_ = true; }
  bool ledge() const { return ledge_; }
  // The ledge's step: the depth of the tip when it formed (m), < 0 without one.
  double ledgeFloorDepth() const { return ledge_floor_; }
  // A ledge forms now at the tip's depth of the last step (an injected
  // ledge, `dentibot sim --ledge-at`: a step the file has cut unseen).
  void formLedge() {
    ledge_ = true;
    if (ledge_floor_ < 0.0) ledge_floor_ = last_tip_depth_;
  }
  double deepestTip() const { return deepest_tip_; }  // m, deepest tip depth seen
  double lastTipDepth() const { return last_tip_depth_; }  // m, the engaged tip's depth in the last step
  double compression() const { return compression_; }  // m, see CuttingConfig::axial_stiffness
  const CanalProfile& profile() const { return profile_; }

 private:
  CanalProfile& profile_;
  CuttingConfig cfg_;
  double initial_volume_ = 0.0;
  double debris_ = 0.0;
  double ledge_timer_ = 0.0;
  bool fractured_ = false, ledge_ = false;
  double deepest_tip_ = 0.0;
  double compression_ = 0.0;
  double ledge_floor_ = -1.0;      // m, see ledgeFloorDepth()
  double last_tip_depth_ = 0.0;    // m, the engaged tip's depth in the last step
  // The wall's push-back from the taper (>= 0), the total radial load and
  // its load-weighted file radius at a file pose.
  struct Engagement {
    double wedge = 0.0, radial = 0.0, radius = 0.0;
  };
  Engagement engagement(const FileSize& file, const control::Transform& T_P_F) const;
  double interferenceLoad(double interference) const;
  double wallSlope(double z) const;
  // The compression after a step of dt with the handpiece feeding at v_axial.
  double solveCompression(const Engagement& e, const SideContact& side, double omega, double v_axial, double dt) const;
  double solveCompressionWithSide(const Engagement& e, const SideContact& side, double omega, double v_axial,
                                  double dt) const;
  // The compression with the tip on the ledge's floor, given the one without
  // it (d_free) and the handpiece's tip depth (the tip at zero compression).
  double solveCompressionOnFloor(const Engagement& e, const SideContact& side, double omega, double v_axial,
                                 double dt, double feed_tip_depth, double d_free) const;
  double floorStiffness() const { return cfg_.wall_stiffness * cfg_.ledge_floor_length; }
};

}  // namespace dentibot::sim
