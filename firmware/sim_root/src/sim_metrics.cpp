#include "dentibot/firmware/sim_metrics.h"

#include <algorithm>
#include <cmath>

namespace dentibot::firmware {

using namespace control;

PathAlignment pathAlignment(const CanalModel& canal, const Transform& T_P_F) {
  PathAlignment a;
  const Vec3 c0 = canal.centre(0.0), t0 = canal.tangent(0.0);
  const Vec3 o = T_P_F.t, d = T_P_F.R.col(2);
  const double along = d.dot(t0);
  if (!(along > 0.5)) return a;  // more than 60 degrees off, or pointing away
  const Vec3 p = o + d * ((c0 - o).dot(t0) / along);
  a.valid = true;
  a.offset = (p - c0).norm();
  a.tilt = std::atan2(d.cross(t0).norm(), along);
  return a;
}

bool s2ExceededInTruth(const SimRunResult& r) {
  const fsm::SupervisorConfig s2;
  return r.max_apical_force > s2.apical_force_limit || r.max_true_axial_torque > s2.axial_torque_limit;
}

SafeReaction firstSafeReaction(const SimRunResult& r, double t) {
  SafeReaction out;
  if (r.first_non_ok >= t) {
    out.t = r.first_non_ok;
    out.reason = r.first_non_ok_reason;
  }
  const int n = std::min(r.timeline_count, static_cast<int>(r.timeline.size()));
  for (int i = 0; i < n; ++i) {
    const StateChange& sc = r.timeline[static_cast<std::size_t>(i)];
    const bool safe = sc.transition == fsm::Transition::kTorqueOverLimit ||
                      sc.transition == fsm::Transition::kHrcTorqueAgain ||
                      sc.transition == fsm::Transition::kHrcBySupervisor || sc.transition == fsm::Transition::kFreeze;
    if (safe && sc.t >= t) {
      if (out.t < 0 || sc.t < out.t) {
        out = SafeReaction{};
        out.t = sc.t;
        out.by_state_machine = true;
        out.transition = sc.transition;
      }
      break;
    }
  }
  return out;
}

SimMetrics::SimMetrics(const SimRunConfig& config, const sim::Plant& plant, double period)
    : cfg_(config),
      period_(period),
      T_F_P_start_(plant.trueToothInFile()),
      tooth_start_G_(plant.trueToothInGround().t),
      file_start_G_(plant.trueFileInGround().t) {
  res_.predicted_lag_error = config.patient_speed / ControlParameters::published().pd[0].k_p;
}

void SimMetrics::observe(const ControllerRecord& r, const sim::Plant& plant, double patient_speed,
                         double patient_angular_speed) {
  const bool not_frozen_before = res_.freeze_time < 0;  // this tick may be the first FREEZE
  const Vec6 e = toothPoseError(plant.trueToothInFile(), T_F_P_start_);
  last_error_ = e;
  tooth_moved_G_ = plant.trueToothInGround().t - tooth_start_G_;
  file_moved_G_ = plant.trueFileInGround().t - file_start_G_;
  const double et = e.head<3>().norm(), er = e.tail<3>().norm();
  sum_t2_ += et * et;
  sum_r2_ += er * er;
  const Vec6 w = plant.contact().wrench_F.vector();
  for (std::size_t i = 0; i < 6; ++i) {
    sum_axis2_[i] += e[static_cast<int>(i)] * e[static_cast<int>(i)];
    sum_abs_w_[i] += std::fabs(w[static_cast<int>(i)]);
    res_.max_abs_wrench[i] = std::fmax(res_.max_abs_wrench[i], std::fabs(w[static_cast<int>(i)]));
  }
  res_.max_translation_error = std::fmax(res_.max_translation_error, et);
  res_.max_rotation_error = std::fmax(res_.max_rotation_error, er);
  ++res_.ticks;
  if (r.verdict == Verdict::kFreeze && res_.freeze_time < 0) res_.freeze_time = static_cast<double>(r.t_ns) * 1e-9;
  if (r.verdict == Verdict::kHrc) ++res_.hrc_ticks;
  if (r.verdict != last_verdict_.verdict || r.reason != last_verdict_.reason) {
    if (res_.verdict_changes < static_cast<int>(res_.verdict_log.size())) {
      res_.verdict_log[static_cast<std::size_t>(res_.verdict_changes)] = {static_cast<double>(r.t_ns) * 1e-9, r.verdict, r.reason};
    }
    ++res_.verdict_changes;
    last_verdict_ = {0, r.verdict, r.reason};
  }
  if (r.apex_warning && res_.first_apex_warning < 0) res_.first_apex_warning = static_cast<double>(r.t_ns) * 1e-9;
  if (r.verdict != Verdict::kOk && res_.first_non_ok < 0) {
    res_.first_non_ok = static_cast<double>(r.t_ns) * 1e-9;
    res_.first_non_ok_reason = r.reason;
  }
  if (cfg_.fault.fault == FaultClass::kPotStuck && plant.time() >= cfg_.fault.at) {
    const double l = plant.trueStringLengths()[static_cast<std::size_t>(cfg_.fault.channel % 6)];
    if (stuck_length_ < 0) {
      stuck_length_ = l;
      stuck_error_ = e.head<3>();
    }
    const double travel = std::fabs(l - stuck_length_);
    const double moved = (e.head<3>() - stuck_error_).norm();
    if (plant.time() <= cfg_.fault.at + 0.5) {
      res_.stuck_travel_half_second = std::fmax(res_.stuck_travel_half_second, travel);
      if (res_.first_non_ok < 0) {
        res_.stuck_error_growth_half_second = std::fmax(res_.stuck_error_growth_half_second, moved);
      }
    }
    if (res_.first_non_ok < 0) {
      res_.stuck_travel_until_non_ok = std::fmax(res_.stuck_travel_until_non_ok, travel);
      res_.stuck_error_growth_until_non_ok = std::fmax(res_.stuck_error_growth_until_non_ok, moved);
    }
  }
  if (res_.first_non_ok < 0) {
    res_.max_error_until_non_ok = std::fmax(res_.max_error_until_non_ok, et);
    res_.max_apical_force_until_non_ok = std::fmax(res_.max_apical_force_until_non_ok, -plant.contact().wrench_F.f.z());
  }
  res_.max_true_axial_torque = std::fmax(res_.max_true_axial_torque, std::fabs(plant.contact().wrench_F.tau.z()));
  if (r.transition != fsm::Transition::kNone) {
    if (res_.timeline_count < static_cast<int>(res_.timeline.size())) {
      StateChange& sc = res_.timeline[static_cast<std::size_t>(res_.timeline_count)];
      sc.t = static_cast<double>(r.t_ns) * 1e-9;
      sc.from = res_.final_state;
      sc.to = r.state;
      sc.transition = r.transition;
      sc.depth = r.depth;
    }
    ++res_.timeline_count;
    if (r.transition == fsm::Transition::kTorqueOverLimit) ++res_.reverse_events;
  }
  res_.final_state = r.state;
  if (res_.fracture_time < 0 && plant.shaping().fractured()) res_.fracture_time = plant.time();
  res_.max_apical_force = std::fmax(res_.max_apical_force, -plant.contact().wrench_F.f.z());
  if (cfg_.canal != nullptr) {
    const Transform T_P_F = plant.trueToothInFile().inverse();
    const double tip_depth = insertionDepth(*cfg_.canal, T_P_F.apply(Vec3(0, 0, plant.config().file.working_length)));
    res_.max_true_depth = std::fmax(res_.max_true_depth, tip_depth);
    if (res_.ledge_time < 0 && plant.shaping().ledge()) {
      res_.ledge_time = plant.time();
      // The step's depth where the wall has one, else (past the apex) the tip's.
      const double floor = plant.shaping().ledgeFloorDepth();
      res_.ledge_depth = floor >= 0.0 ? insertionDepth(*cfg_.canal, Vec3(0, 0, floor)) : tip_depth;
    }
    if (cfg_.procedure) {
      last_alignment_ = pathAlignment(*cfg_.canal, T_P_F);
      if (last_alignment_.valid) {
        ++path_ticks_;
        sum_offset2_ += last_alignment_.offset * last_alignment_.offset;
        sum_tilt2_ += last_alignment_.tilt * last_alignment_.tilt;
        res_.max_path_offset = std::fmax(res_.max_path_offset, last_alignment_.offset);
        res_.max_path_tilt = std::fmax(res_.max_path_tilt, last_alignment_.tilt);
      } else {
        // An axis that does not cross the entrance is as far off as it gets.
        res_.max_path_offset = INFINITY;
        res_.max_path_tilt = std::fmax(res_.max_path_tilt, kPi / 3);
      }
    }
  }
  res_.max_abs_cutting_torque = std::fmax(res_.max_abs_cutting_torque, std::fabs(plant.cutting().torque));
  // What S3 judged, up to its own or any other FREEZE (that tick included).
  if (not_frozen_before) {
    res_.max_patient_speed_estimate = std::fmax(res_.max_patient_speed_estimate, patient_speed);
    res_.max_patient_angular_speed_estimate =
        std::fmax(res_.max_patient_angular_speed_estimate, patient_angular_speed);
  }
  if (static_cast<double>(r.t_ns) * 1e-9 > 0.5) {  // after the sensor's start-up
    res_.max_free_air_force = std::fmax(res_.max_free_air_force, r.wrench_F.head<3>().norm());
    res_.max_free_air_torque = std::fmax(res_.max_free_air_torque, r.wrench_F.tail<3>().norm());
  }
  if (res_.freeze_time >= 0 && plant.time() > res_.freeze_time + period_ + 0.2) {
    // The arm decelerates through its lag; 0.2 s later it must be at rest.
    res_.max_joint_speed_after_freeze = std::fmax(res_.max_joint_speed_after_freeze, plant.arm().qdot().cwiseAbs().maxCoeff());
  }
}

void SimMetrics::ErrorSums::add(const Vec6& e, PoseEstimateErrors* out) {
  const double et = e.head<3>().norm(), er = e.tail<3>().norm();
  t2 += et * et;
  r2 += er * er;
  out->max_translation = std::fmax(out->max_translation, et);
  out->max_rotation = std::fmax(out->max_rotation, er);
}

void SimMetrics::ErrorSums::finish(std::uint64_t n, PoseEstimateErrors* out) const {
  if (n == 0) return;
  out->rms_translation = std::sqrt(t2 / static_cast<double>(n));
  out->rms_rotation = std::sqrt(r2 / static_cast<double>(n));
}

void SimMetrics::observeEstimate(const ControllerApp::PatientEstimate& p, const sim::Plant& plant) {
  const Transform truth_G = plant.trueToothInGround();
  const bool have_last = have_last_truth_;
  const Transform last = last_truth_G_;
  have_last_truth_ = true;
  last_truth_G_ = truth_G;
  if (!p.valid || plant.time() < kEstimateSettle || !have_last) return;
  const Transform T_F_P = plant.trueToothInFile();
  const Transform F_inv = p.T_G_F.inverse();
  estimator_sums_.add(toothPoseError(F_inv * p.T_G_P_estimator, T_F_P), &res_.estimator_error);
  tracker_sums_.add(toothPoseError(F_inv * p.T_G_P_tracker, T_F_P), &res_.tracker_error);
  ptm_sums_.add(toothPoseError(F_inv * p.T_G_P_ptm, T_F_P), &res_.ptm_error);
  ++estimate_ticks_;
  nis_sum_ += p.nis;
  if (p.nis_window_valid && (cfg_.fault.at < 0.0 || plant.time() < cfg_.fault.at)) {
    res_.max_innovation_sum = std::fmax(res_.max_innovation_sum, p.nis_window_sum);
  }
  // The truth's speeds by the difference over one tick (its motion is smooth).
  res_.peak_true_speed = std::fmax(res_.peak_true_speed, (truth_G.t - last.t).norm() / period_);
  res_.peak_true_angular_speed =
      std::fmax(res_.peak_true_angular_speed, rotationVector(truth_G.R * last.R.transpose()).norm() / period_);
  res_.peak_estimator_speed = std::fmax(res_.peak_estimator_speed, p.v_G.norm());
  res_.peak_estimator_angular_speed = std::fmax(res_.peak_estimator_angular_speed, p.w_G.norm());
}

void SimMetrics::finish(const sim::Plant& plant) {
  // S2's quantities at the plant's step, between the ticks too.
  res_.max_true_axial_torque = std::fmax(res_.max_true_axial_torque, plant.peakAxialTorque());
  res_.max_apical_force = std::fmax(res_.max_apical_force, plant.peakApicalForce());
  estimator_sums_.finish(estimate_ticks_, &res_.estimator_error);
  tracker_sums_.finish(estimate_ticks_, &res_.tracker_error);
  ptm_sums_.finish(estimate_ticks_, &res_.ptm_error);
  res_.estimate_ticks = estimate_ticks_;
  if (estimate_ticks_ > 0) res_.mean_estimator_nis = nis_sum_ / static_cast<double>(estimate_ticks_);
  if (res_.ticks > 0) {
    res_.rms_translation_error = std::sqrt(sum_t2_ / static_cast<double>(res_.ticks));
    res_.rms_rotation_error = std::sqrt(sum_r2_ / static_cast<double>(res_.ticks));
    for (std::size_t i = 0; i < 6; ++i) {
      res_.rms_axis_error[i] = std::sqrt(sum_axis2_[i] / static_cast<double>(res_.ticks));
      res_.mean_abs_wrench[i] = sum_abs_w_[i] / static_cast<double>(res_.ticks);
    }
  }
  if (path_ticks_ > 0) {
    res_.path_alignment = true;
    res_.rms_path_offset = std::sqrt(sum_offset2_ / static_cast<double>(path_ticks_));
    res_.rms_path_tilt = std::sqrt(sum_tilt2_ / static_cast<double>(path_ticks_));
  }
  res_.canal_volume_before = plant.shaping().initialVolume();
  res_.canal_volume_after = plant.shaping().volume();
  for (int i = 0; i < sim::CanalProfile::kSamples; ++i) {
    res_.shaped_radius[static_cast<std::size_t>(i)] = plant.shaping().profile().radiusSample(i);
  }
  res_.file_fractured = plant.shaping().fractured();
  res_.ledge = plant.shaping().ledge();
  res_.removed_volume = plant.shaping().volume() - plant.shaping().initialVolume();
}

void writeTraceHeader(std::FILE* f) {
  std::fprintf(f,
               "t_s,verdict,reason,ptm_status,ptm_iterations,"
               "true_ex_mm,true_ey_mm,true_ez_mm,true_erx_deg,true_ery_deg,true_erz_deg,"
               "est_ex_mm,est_ey_mm,est_ez_mm,est_erx_deg,est_ery_deg,est_erz_deg,"
               "vx_mm_s,vy_mm_s,vz_mm_s,wx_deg_s,wy_deg_s,wz_deg_s,"
               "qd1_deg_s,qd2_deg_s,qd3_deg_s,qd4_deg_s,qd5_deg_s,qd6_deg_s,condition,rate_limited,"
               "f_x_N,f_y_N,f_z_N,tau_x_mNm,tau_y_mNm,tau_z_mNm,state,depth_mm,desired_force_N,spin_rpm");
  for (const TaskSpec& t : kTaskTable) std::fprintf(f, ",%s_ns", t.name);
  std::fprintf(f, ",tooth_dx_mm,tooth_dy_mm,tooth_dz_mm,file_dx_mm,file_dy_mm,file_dz_mm\n");
}

void writeTraceRow(std::FILE* f, const ControllerRecord& r, const Vec6& e, const ExecutiveStats& stats,
                   const Vec3& tooth_moved_G, const Vec3& file_moved_G) {
  std::fprintf(f, "%.4f,%s,%s,%s,%u", static_cast<double>(r.t_ns) * 1e-9, toString(r.verdict), toString(r.reason),
               toString(static_cast<PtmStatus>(r.ptm_status)), unsigned(r.ptm_iterations));
  for (int i = 0; i < 6; ++i) std::fprintf(f, ",%.5f", i < 3 ? e[i] * 1e3 : radToDeg(e[i]));
  for (int i = 0; i < 6; ++i) std::fprintf(f, ",%.5f", i < 3 ? r.error[i] * 1e3 : radToDeg(r.error[i]));
  for (int i = 0; i < 6; ++i) std::fprintf(f, ",%.5f", i < 3 ? r.twist_F[i] * 1e3 : radToDeg(r.twist_F[i]));
  for (int i = 0; i < 6; ++i) std::fprintf(f, ",%.5f", radToDeg(r.qdot[i]));
  std::fprintf(f, ",%.3f,%d", r.condition, r.rate_limited ? 1 : 0);
  for (int i = 0; i < 6; ++i) std::fprintf(f, ",%.5f", i < 3 ? r.wrench_F[i] : r.wrench_F[i] * 1e3);
  std::fprintf(f, ",%s,%.4f,%.3f,%.1f", fsm::toString(r.state), r.depth * 1e3, r.desired_force, r.spin_rpm);
  for (const TaskStats& t : stats.tasks) std::fprintf(f, ",%lld", static_cast<long long>(t.last_ns));
  for (int i = 0; i < 3; ++i) std::fprintf(f, ",%.4f", tooth_moved_G[i] * 1e3);
  for (int i = 0; i < 3; ++i) std::fprintf(f, ",%.4f", file_moved_G[i] * 1e3);
  std::fprintf(f, "\n");
}

void SimProgress::update(const ControllerRecord& r, const Vec6& e, const PathAlignment* alignment, bool procedure,
                         bool last_tick) {
  if (out_ == nullptr) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ <= std::chrono::milliseconds(300) && !last_tick) return;
  last_ = now;
  char error[96];
  if (alignment == nullptr) {
    std::snprintf(error, sizeof error, "tracking error %.3f mm %.3f deg", e.head<3>().norm() * 1e3, radToDeg(e.tail<3>().norm()));
  } else if (alignment->valid) {
    std::snprintf(error, sizeof error, "alignment %.3f mm %.3f deg", alignment->offset * 1e3, radToDeg(alignment->tilt));
  } else {
    std::snprintf(error, sizeof error, "alignment: the axis misses the entrance");
  }
  std::fprintf(out_, "  t %7.2f s  %-6s  %-16s  %s  depth %.2f mm  |f_z| %.2f N  |tau_z| %.2f mN*m\n",
               static_cast<double>(r.t_ns) * 1e-9, toString(r.verdict), procedure ? fsm::toString(r.state) : "fixed scheme",
               error, r.depth * 1e3, std::fabs(r.wrench_F[2]), std::fabs(r.wrench_F[5]) * 1e3);
  std::fflush(out_);
}

}  // namespace dentibot::firmware
