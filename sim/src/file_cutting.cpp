#include "dentibot/sim/file_cutting.h"

#include <algorithm>
#include <cmath>

namespace dentibot::sim {

using control::kPi;
using control::Transform;
using control::Vec3;

namespace {

constexpr double kSlideRegularisation = 1e-4;  // m/s: below it friction fades linearly

// The axial share of a wall friction `load` (mu N) on a part of the file
// sliding in at v while its surface turns at c = omega r: load v / |(v, c, eps)|.
double axialFriction(double load, double v, double c) {
  return load * v / std::sqrt(v * v + c * c + kSlideRegularisation * kSlideRegularisation);
}

}  // namespace

CanalShaping::CanalShaping(CanalProfile& profile, const CuttingConfig& config) : profile_(profile), cfg_(config) {
  initial_volume_ = volume();
}

double CanalShaping::volume() const {
  double v = 0.0;
  for (int i = 0; i + 1 < CanalProfile::kSamples; ++i) {
    const double h = profile_.arcLengthSample(i + 1) - profile_.arcLengthSample(i);
    const double a = profile_.radiusSample(i), b = profile_.radiusSample(i + 1);
    v += kPi * h * (a * a + a * b + b * b) / 3.0;  // conical frustum per interval
  }
  return v;
}

double CanalShaping::interferenceLoad(double interference) const {
  return std::fmin(cfg_.wall_stiffness * interference, cfg_.wall_yield_load);  // N/m
}

double CanalShaping::wallSlope(double z) const {
  // The narrowing wall's inclination, -dr_c/dz, by central differences.
  const double apex = profile_.apexDepth();
  const double h = profile_.spacing();
  const double z0 = std::fmax(0.0, z - h), z1 = std::fmin(apex, z + h);
  return (profile_.radiusAtDepth(z0) - profile_.radiusAtDepth(z1)) / (z1 - z0);
}

CanalShaping::Engagement CanalShaping::engagement(const FileSize& file, const Transform& T_P_F) const {
  Engagement e;
  const double L = file.working_length;
  const double ds = L / kStations;
  double moment = 0.0;
  for (int k = 0; k < kStations; ++k) {
    const double u = (k + 0.5) * ds;
    const double z = T_P_F.apply(Vec3(0, 0, L - u)).z();
    if (z <= 0.0 || z > profile_.apexDepth()) continue;
    const double interference = file.radiusFromTip(u) - profile_.radiusAtDepth(z);
    if (interference <= 0.0) continue;
    const double Fr = interferenceLoad(interference) * ds;
    e.radial += Fr;
    e.wedge += Fr * std::fmax(0.0, wallSlope(z));
    moment += Fr * file.radiusFromTip(u);
  }
  if (e.radial > 0.0) e.radius = moment / e.radial;
  return e;
}

double CanalShaping::solveCompression(const Engagement& e, const SideContact& side, double omega, double v_axial,
                                      double dt) const {
  // With a lateral contact in the chain, the two-term balance; without one
  // (no lateral contact, or the rigid plant) the closed form below.
  if (side.friction * side.normal > 0.0) return solveCompressionWithSide(e, side, omega, v_axial, dt);
  const double k = cfg_.axial_stiffness;
  const double friction = cfg_.rub_friction * e.radial;
  if (friction <= 0.0) return e.wedge / k;  // nothing holds the file: the spring carries the wedge's push only
  // Balance of the spring and the wall on the engaged part, which slides in
  // at v_e:  k d = wedge + mu Fr v_e / |(v_e, omega r, eps)|.  With
  // g = (k d - wedge) / (mu Fr) in (-1, 1): v_e = c g / sqrt(1 - g^2). The
  // compression follows the feed less the sliding, implicitly:
  //   d = d_old + (v_axial - v_e(d)) dt,
  // whose left minus right side grows with d: bisection on the g interval.
  const double c = std::sqrt(omega * e.radius * omega * e.radius + kSlideRegularisation * kSlideRegularisation);
  double lo = (e.wedge - friction) / k, hi = (e.wedge + friction) / k;
  for (int i = 0; i < 60; ++i) {
    const double d = 0.5 * (lo + hi);
    const double g = std::clamp((k * d - e.wedge) / friction, -1.0 + 1e-12, 1.0 - 1e-12);
    const double v_e = c * g / std::sqrt(1.0 - g * g);
    if (d - compression_ - (v_axial - v_e) * dt > 0.0) {
      hi = d;
    } else {
      lo = d;
    }
  }
  return 0.5 * (lo + hi);
}

double CanalShaping::solveCompressionWithSide(const Engagement& e, const SideContact& side, double omega,
                                              double v_axial, double dt) const {
  const double k = cfg_.axial_stiffness;
  const double cut_friction = cfg_.rub_friction * e.radial;
  const double side_friction = side.friction * side.normal;
  // The same balance with the lateral contact's friction beside the cutting
  // engagement's: k d = wedge + sum_i mu_i N_i v_e / |(v_e, omega r_i, eps)|,
  // d = d_old + (v_axial - v_e) dt. The spring's side falls with v_e and the
  // wall's rises: one root, by bisection on v_e within the speed the
  // spring's whole load could give.
  const double c_cut = omega * e.radius, c_side = omega * side.radius;
  const double spring0 = k * (compression_ + v_axial * dt) - e.wedge;  // the spring's side at v_e = 0
  auto excess = [&](double v) {
    return spring0 - k * dt * v - axialFriction(cut_friction, v, c_cut) - axialFriction(side_friction, v, c_side);
  };
  const double bound = (std::fabs(spring0) + cut_friction + side_friction) / (k * dt) + 1e-9;
  double lo = -bound, hi = bound;
  for (int i = 0; i < 64; ++i) {
    const double v = 0.5 * (lo + hi);
    (excess(v) > 0.0 ? lo : hi) = v;
  }
  return compression_ + (v_axial - 0.5 * (lo + hi)) * dt;
}

double CanalShaping::solveCompressionOnFloor(const Engagement& e, const SideContact& side, double omega,
                                             double v_axial, double dt, double feed_tip_depth, double d_free) const {
  // The free balance with the floor's push beside the wall's:
  //   k d = wedge + friction(v_e) + k_floor (tip - d - floor),
  // v_e = v_axial - (d - d_old) / dt. The left minus right side grows with
  // d; at d_free it is minus the floor's push, with the tip on the floor's
  // surface it is positive: bisection between the two.
  const double k = cfg_.axial_stiffness, k_floor = floorStiffness();
  const double cut_friction = cfg_.rub_friction * e.radial;
  const double side_friction = side.friction * side.normal;
  const double c_cut = omega * e.radius, c_side = omega * side.radius;
  auto excess = [&](double d) {
    const double v = v_axial - (d - compression_) / dt;
    const double friction = axialFriction(cut_friction, v, c_cut) + axialFriction(side_friction, v, c_side);
    return k * d - e.wedge - friction - k_floor * std::fmax(0.0, feed_tip_depth - d - ledge_floor_);
  };
  double lo = d_free, hi = feed_tip_depth - ledge_floor_;
  for (int i = 0; i < 64; ++i) {
    const double d = 0.5 * (lo + hi);
    (excess(d) > 0.0 ? hi : lo) = d;
  }
  return 0.5 * (lo + hi);
}

CuttingOutput CanalShaping::step(const FileSize& file, const Transform& T_P_F_feed, double omega, double v_feed,
                                 double tip_lateral_force, double dt, const SideContact& side) {
  CuttingOutput out;
  const double L = file.working_length;
  deepest_tip_ = std::fmax(deepest_tip_, T_P_F_feed.apply(Vec3(0, 0, L)).z());
  if (fractured_) return out;  // the fragment stays behind; the handpiece feels nothing of it
  // The engaged file lags the handpiece's feed by the chain's compression.
  Transform T_P_F = T_P_F_feed;
  double v_axial = v_feed;
  const double feed_tip_depth = T_P_F_feed.apply(Vec3(0, 0, L)).z();
  const bool has_floor = ledge_floor_ >= 0.0;  // a ledge's step, whether or not the tip is on it
  double floor_force = 0.0;
  if (cfg_.axial_stiffness > 0.0 && dt > 0.0) {
    const Transform lagged = T_P_F_feed * Transform::fromParts(control::Mat3::Identity(), Vec3(0, 0, -compression_));
    const Engagement e = engagement(file, lagged);
    double d = solveCompression(e, side, omega, v_feed, dt);
    if (has_floor && feed_tip_depth - d > ledge_floor_) {
      d = solveCompressionOnFloor(e, side, omega, v_feed, dt, feed_tip_depth, d);
      floor_force = floorStiffness() * std::fmax(0.0, feed_tip_depth - d - ledge_floor_);
    }
    v_axial = v_feed - (d - compression_) / dt;
    compression_ = d;
    T_P_F = T_P_F_feed * Transform::fromParts(control::Mat3::Identity(), Vec3(0, 0, -compression_));
  } else if (has_floor) {
    floor_force = floorStiffness() * std::fmax(0.0, feed_tip_depth - ledge_floor_);  // the rigid feed on the floor
  }
  out.compression = compression_;
  out.engaged_velocity = v_axial;
  const double tip_depth = T_P_F.apply(Vec3(0, 0, L)).z();
  last_tip_depth_ = tip_depth;
  const bool rotating = std::fabs(omega) > 1.0;
  const bool forward = omega > 1.0;
  const double ds = L / kStations;
  const double apex = profile_.apexDepth();
  const double h = profile_.spacing();
  double torque = 0.0;
  for (int k = 0; k < kStations; ++k) {
    const double u = (k + 0.5) * ds;  // from the tip
    const double z = T_P_F.apply(Vec3(0, 0, L - u)).z();
    if (z <= 0.0 || z > apex) continue;
    const double r_c = profile_.radiusAtDepth(z);
    const double r_f = file.radiusFromTip(u);
    const double interference = r_f - r_c;
    if (interference <= 0.0) continue;
    const double q = interferenceLoad(interference);
    const double Fr = q * ds;
    out.radial_load += Fr;
    out.engaged_length += ds;
    // The narrowing wall's inclination pushes the file back out.
    out.axial_force -= Fr * std::fmax(0.0, wallSlope(z));
    // The wall's tangential force opposes the surface's sliding velocity
    // (axial v, circumferential omega r_f): its axial share resists the feed,
    // its circumferential share is the torque. Continuous through omega = 0.
    const double v_t = omega * r_f;
    const double v_slide = std::sqrt(v_axial * v_axial + v_t * v_t + kSlideRegularisation * kSlideRegularisation);
    out.axial_force -= cfg_.rub_friction * Fr * v_axial / v_slide;
    if (rotating) {
      torque += (forward ? cfg_.cutting_coefficient * (1.0 + debris_) : cfg_.rub_friction) * Fr * r_f *
                std::fabs(v_t) / v_slide;
    }
    if (forward) {
      // Archard: area removed per time = k * q * sliding speed, spread as a ring.
      const double dr = cfg_.wear_coefficient * q * omega * r_f / (2.0 * kPi * r_c) * dt;
      const int lo = std::max(0, static_cast<int>(std::ceil((z - 0.5 * ds) / h)));
      const int hi = std::min(CanalProfile::kSamples - 1, static_cast<int>(std::floor((z + 0.5 * ds) / h)));
      for (int i = lo; i <= hi; ++i) {
        // Never wider than the file at that sample's own depth.
        const double r_old = profile_.radiusSample(i);
        const double r_new = std::fmin(file.radiusFromTip(u + (z - i * h)), r_old + dr);
        if (r_new > r_old) {
          out.removed_volume += kPi * (r_new * r_new - r_old * r_old) * h;
          profile_.widenSample(i, r_new);
        }
      }
    }
  }
  // The ledge's floor pushes the tip back; it cuts nothing and turns nothing.
  out.axial_force -= floor_force;
  out.ledge_floor_force = floor_force;
  out.torque = rotating ? -std::copysign(torque, omega) : 0.0;
  if (forward) {
    debris_ += out.removed_volume * cfg_.debris_per_volume;
  } else if (rotating) {
    debris_ *= std::exp(-dt / cfg_.debris_clear_time);
  }
  // Fracture (latched): torsion or compression well beyond S2.
  if (std::fabs(out.torque) > cfg_.fracture_torque || -out.axial_force > cfg_.fracture_force) fractured_ = true;
  // Ledge (latched): the tip digging sideways while cutting, or past the apex.
  ledge_timer_ = (forward && tip_lateral_force > cfg_.ledge_force) ? ledge_timer_ + dt : 0.0;
  if (ledge_timer_ >= cfg_.ledge_time - 1e-9) {
    ledge_ = true;
    if (ledge_floor_ < 0.0) ledge_floor_ = tip_depth;  // the step the tip has cut into the wall
  }
  if (tip_depth > apex + cfg_.over_instrumentation) ledge_ = true;  // through the apex: no step to rest on
  return out;
}

}  // namespace dentibot::sim
