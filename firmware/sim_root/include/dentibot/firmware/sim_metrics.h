// What a simulated run measures: each tick's published record beside the
// plant's truth at the same instant (tracking error, true contact wrench,
// depth, cutting, the verdict and state timelines), summed into
// SimRunResult; and the per-tick trace CSV.
#pragma once

#include <chrono>
#include <cstdio>

#include "dentibot/firmware/executive.h"
#include "dentibot/firmware/sim_run.h"
#include "dentibot/sim/plant.h"

namespace dentibot::firmware {

// How the file lines up with the canal, for procedure runs (S3 across the
// path): the file advances along z_F into the canal, so its pose against
// the start pose says nothing of alignment. offset: in the plane through
// the path's entrance point normal to the path's entrance tangent, the
// distance from that point to where the file's axis crosses the plane;
// tilt: the angle between the file's axis and that tangent. Invalid when
// the axis is more than 60 degrees off the tangent (it never crosses the
// plane near the entrance).
struct PathAlignment {
  bool valid = false;
  double offset = 0.0;  // m
  double tilt = 0.0;    // rad
};
PathAlignment pathAlignment(const control::CanalModel& canal, const control::Transform& T_P_F);

// A run's first safe answer from t (s) on: the state machine's Reverse or
// its HRC or FREEZE override, or the supervisor's verdict leaving OK,
// whichever came first (t = -1: none) — what the fault campaign and the
// obstruction study count as the reaction to a fault.
struct SafeReaction {
  double t = -1.0;
  bool by_state_machine = false;
  fsm::Transition transition = fsm::Transition::kNone;  // by_state_machine
  FreezeReason reason = FreezeReason::kNone;             // otherwise
};
SafeReaction firstSafeReaction(const SimRunResult& r, double t);

// S2 passed in the plant's truth at any plant step of the run: the apical
// force above, or the axial torque above, the supervisor's S2 limits.
bool s2ExceededInTruth(const SimRunResult& r);

class SimMetrics {
 public:
  SimMetrics(const SimRunConfig& config, const sim::Plant& plant, double period);

  // One tick: the record and the plant's truth now; patient speeds as the
  // controller estimates them.
  void observe(const ControllerRecord& r, const sim::Plant& plant, double patient_speed, double patient_angular_speed);
  // The patient-pose estimates of this tick against the plant's truth (the
  // tooth in {F}; the speeds in the world), from kEstimateSettle on.
  static constexpr double kEstimateSettle = 2.0;  // s, the estimators' start-up
  void observeEstimate(const ControllerApp::PatientEstimate& p, const sim::Plant& plant);
  // The run's figures (the caller adds what only it knows).
  SimRunResult& result() { return res_; }
  void finish(const sim::Plant& plant);
  // The true tooth-pose error of the last observed tick.
  const control::Vec6& lastError() const { return last_error_; }
  // The true alignment with the canal's path of the last tick (procedure runs).
  const PathAlignment& lastAlignment() const { return last_alignment_; }
  // How far the tooth (the patient) and the file (the robot) have moved in
  // {G} since the start, at the last tick (true, m).
  const control::Vec3& lastToothDisplacement() const { return tooth_moved_G_; }
  const control::Vec3& lastFileDisplacement() const { return file_moved_G_; }

 private:
  const SimRunConfig& cfg_;
  double period_;
  control::Transform T_F_P_start_;
  control::Vec3 tooth_start_G_, file_start_G_;
  control::Vec3 tooth_moved_G_ = control::Vec3::Zero(), file_moved_G_ = control::Vec3::Zero();
  SimRunResult res_;
  double stuck_length_ = -1.0;  // m, the stuck string's true length at the injection
  control::Vec3 stuck_error_ = control::Vec3::Zero();  // the true error at the injection
  VerdictChange last_verdict_;
  double sum_t2_ = 0, sum_r2_ = 0;
  double sum_offset2_ = 0, sum_tilt2_ = 0;
  std::uint64_t path_ticks_ = 0;
  PathAlignment last_alignment_;
  std::array<double, 6> sum_axis2_{}, sum_abs_w_{};
  control::Vec6 last_error_ = control::Vec6::Zero();
  struct ErrorSums {
    double t2 = 0, r2 = 0;
    void add(const control::Vec6& e, PoseEstimateErrors* out);
    void finish(std::uint64_t n, PoseEstimateErrors* out) const;
  };
  ErrorSums estimator_sums_, tracker_sums_, ptm_sums_;
  std::uint64_t estimate_ticks_ = 0;
  double nis_sum_ = 0;
  bool have_last_truth_ = false;
  control::Transform last_truth_G_;
};

// The per-tick trace (deterministic: no wall-clock values in it). Its
// columns (1-based, for gnuplot): 41 fixed ones, one per task, then the
// tooth's and the file's true displacement in {G} since the start.
constexpr int kTraceToothDisplacementColumn = 41 + kTaskCount + 1;  // tooth_dx_mm, then dy, dz
constexpr int kTraceFileDisplacementColumn = kTraceToothDisplacementColumn + 3;  // file_dx_mm, then dy, dz
void writeTraceHeader(std::FILE* f);
// tooth_moved_G, file_moved_G: SimMetrics' displacements of the tick.
void writeTraceRow(std::FILE* f, const ControllerRecord& r, const control::Vec6& true_error, const ExecutiveStats& stats,
                   const control::Vec3& tooth_moved_G, const control::Vec3& file_moved_G);

// A progress line at most every 0.3 s of wall time (and at the end).
class SimProgress {
 public:
  explicit SimProgress(std::FILE* out) : out_(out), last_(std::chrono::steady_clock::now()) {}
  // alignment: procedure runs on a canal (nullptr: the tracking error is shown).
  void update(const ControllerRecord& r, const control::Vec6& true_error, const PathAlignment* alignment, bool procedure,
              bool last_tick);

 private:
  std::FILE* out_;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace dentibot::firmware
