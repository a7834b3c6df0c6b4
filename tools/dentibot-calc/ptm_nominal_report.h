// Numbers that justify the PTM nominal pose (docs/ptm-nominal-pose.md):
// stroke use, conditioning, string clearance and Newton's basin over the S1
// workspace, for a candidate nominal pose.
#pragma once

#include <cstdint>
#include <ostream>

#include "dentibot/control/ptm.h"

namespace dentibot::tools {

struct PtmNominalReport {
  int workspace_poses = 0;
  int outside_stroke = 0;
  double max_stroke_use_m = 0.0;     // max |l - l_nominal|
  double min_sigma = 0.0;            // smallest singular value of dl/dp (angles scaled by 20 mm/rad)
  double max_sigma = 0.0;
  double min_clearance_m = 0.0;      // string-string
  bool det_sign_constant = false;    // no singular surface crossed inside the set
  int newton_trials = 0;
  int newton_to_truth = 0;           // landed on the true pose from 20 mm away
  int newton_max_iterations = 0;
  double yaw_min_rad = 0.0, yaw_max_rad = 0.0;  // about the file axis, strings within stroke and sigma > 0.2 min_sigma
};

PtmNominalReport evaluatePtmNominal(const control::Transform& T_B_A_nominal, std::uint32_t seed);
void printPtmNominalReport(std::ostream& os, const control::Transform& T_B_A_nominal, const PtmNominalReport& r);

}  // namespace dentibot::tools
