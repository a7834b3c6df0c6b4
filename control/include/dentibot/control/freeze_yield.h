// The arm yields to a load that grows on the file while it is frozen.
//
// A FREEZE halts the automated motion (SPEC 8). A halted arm is safe as
// long as the patient is still; a jaw that moves on against the halted
// file (the jerk that froze it, a patient flinching after it) presses the
// file into the wall or towards the apex, harder the further it goes. The
// controller therefore keeps one behaviour after a FREEZE: while the
// contact force on the file exceeds `force_threshold`, the file moves
// along that force, away from the tissue pushing it, at
//
//     v_F = min(gain * (|f| - force_threshold), max_speed) * f / |f|,
//
// no rotation, and never towards the apex (+z of {F}): a file the canal
// pulls in (a turning file's screw-in, friction as it stops) is held, not
// let in deeper; only the lateral part of such a force moves it. Below the
// threshold it stays where it was halted. The force
// is the one the position loop would have felt (the compensated wrench in
// {F}); nothing else is commanded, and a FREEZE whose cause makes the force
// or the arm untrustworthy holds the arm still instead
// (fsm::freezeAllowsYield; docs/freeze-yield.md).
//
// Units: N, m/s, m/s per N. Pure: no clock, no I/O, no heap.
#pragma once

#include "dentibot/control/spatial.h"

namespace dentibot::control {

struct FreezeYieldConfig {
  bool enabled = true;
  // The procedure's largest desired push (1.0 N, SPEC 8): a file halted
  // with the load it was driven with stays put; beyond it something pushes
  // harder than the controller ever did. Below the supervisor's HRC margin
  // (3.0 N), so the yield acts before S2's 3.9 N.
  double force_threshold = 1.0;  // N
  // Half the gain at which the loop through the file's axial chain (10 N/mm,
  // sim/file_cutting.h) with the arm's 15 ms lag, the wrench one tick old and
  // the command one tick in transport loses stability (FreezeYieldLoop:
  // K = 0.48 per tick), a gain margin of 2. docs/freeze-yield.md.
  double gain = 2.4e-3;      // m/s per N beyond the threshold
  double max_speed = 15e-3;  // m/s: above the fastest jaw motion the fault campaign injects (10 mm/s)
};

// The file's yield velocity in {F} for the contact force f_F on it.
Vec3 freezeYieldVelocity(const FreezeYieldConfig& config, const Vec3& f_F);

// The yield's loop through a contact of stiffness k, linearised above the
// threshold: the force sampled at one tick is used at the next
// (wrench_age_ticks), the command computed from it moves the arm
// transport_ticks later through the arm's first-order lag (the Meca500's,
// sim/arm_plant.h; the same chain as control/lateral_force_loop.h), and
// the contact pushes back with f = -k x. Only the loop gain per tick
//     K = k * gain * inner_period
// matters. The map from one tick's state to the next is built column by
// column by running freezeYieldVelocity on unit states; the loop is stable
// while its spectral radius is below 1.
struct FreezeYieldLoop {
  double inner_period = 0.01;  // s
  double arm_lag = 0.015;      // s
  int transport_ticks = 1;     // 0..4
  int wrench_age_ticks = 1;    // 0..4
};

double freezeYieldSpectralRadius(const FreezeYieldLoop& loop, double loop_gain);
// The smallest K > 0 at which the spectral radius reaches 1 (bisection to
// 1e-6 on (0, k_max]); k_max if the loop is stable up to it.
double criticalFreezeYieldLoopGain(const FreezeYieldLoop& loop, double k_max = 4.0);

}  // namespace dentibot::control
