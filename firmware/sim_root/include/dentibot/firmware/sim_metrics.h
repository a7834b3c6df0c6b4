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

class SimMetrics {
 public:
  SimMetrics(const SimRunConfig& config, const sim::Plant& plant, double period);

  // One tick: the record and the plant's truth now; patient speeds as the
  // controller estimates them.
  void observe(const ControllerRecord& r, const sim::Plant& plant, double patient_speed, double patient_angular_speed);
  // The run's figures (the caller adds what only it knows).
  SimRunResult& result() { return res_; }
  void finish(const sim::Plant& plant);
  // The true tooth-pose error of the last observed tick.
  const control::Vec6& lastError() const { return last_error_; }

 private:
  const SimRunConfig& cfg_;
  double period_;
  control::Transform T_F_P_start_;
  SimRunResult res_;
  VerdictChange last_verdict_;
  double sum_t2_ = 0, sum_r2_ = 0;
  std::array<double, 6> sum_axis2_{}, sum_abs_w_{};
  control::Vec6 last_error_ = control::Vec6::Zero();
};

// The per-tick trace (deterministic: no wall-clock values in it).
void writeTraceHeader(std::FILE* f);
void writeTraceRow(std::FILE* f, const ControllerRecord& r, const control::Vec6& true_error, const ExecutiveStats& stats);

// A progress line at most every 0.3 s of wall time (and at the end).
class SimProgress {
 public:
  explicit SimProgress(std::FILE* out) : out_(out), last_(std::chrono::steady_clock::now()) {}
  void update(const ControllerRecord& r, const control::Vec6& true_error, bool procedure, bool last_tick);

 private:
  std::FILE* out_;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace dentibot::firmware
