#include "ptm_nominal_report.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <random>

#include "dentibot/control/ptm_workspace.h"
#include "ptm_analysis.h"

namespace dentibot::tools {

using namespace control;

namespace {

constexpr double kAngleScale = 0.02;  // m per rad, as the solver's conditioning check

Eigen::Matrix<double, 6, 6> scaledJacobian(const PtmSolver& s, const Transform& T) {
  PtmJacobian J = s.lengthJacobian(poseFromTransform(T), nullptr);
  for (int c = 3; c < 6; ++c) J.col(c) /= kAngleScale;
  return J;
}

}  // namespace

PtmNominalReport evaluatePtmNominal(const Transform& N, std::uint32_t seed) {
  const PtmGeometry g = ptmPublishedGeometry();
  const PtmSolver s(g, PtmSolver::strokeAt(g, N, kPtmHalfStroke), PtmSolverConfig{});
  const S1Workspace ws;
  PtmNominalReport r;
  r.min_sigma = 1e9;
  r.min_clearance_m = 1e9;
  const double det0 = scaledJacobian(s, N).determinant();
  r.det_sign_constant = true;

  // Grid over the cylinder and the +-10 deg roll/pitch, +-5 deg yaw box.
  const int nh = 7, nr = 3, na = 8, nt = 5, ny = 3;
  for (int ih = 0; ih < nh; ++ih)
    for (int ir = 0; ir < nr; ++ir)
      for (int ia = 0; ia < (ir == 0 ? 1 : na); ++ia)
        for (int iroll = 0; iroll < nt; ++iroll)
          for (int ipitch = 0; ipitch < nt; ++ipitch)
            for (int iyaw = 0; iyaw < ny; ++iyaw) {
              const double h = ws.height * (ih / double(nh - 1) - 0.5);
              const double rad = 0.5 * ws.diameter * ir / double(nr - 1);
              const double ang = 2 * kPi * ia / na;
              const double roll = ws.tilt * (2.0 * iroll / (nt - 1) - 1.0);
              const double pitch = ws.tilt * (2.0 * ipitch / (nt - 1) - 1.0);
              const double yaw = degToRad(5.0) * (2.0 * iyaw / (ny - 1) - 1.0);
              const Transform T = s1WorkspacePose(N, h, rad, ang, roll, pitch, yaw);
              ++r.workspace_poses;
              const StringLengths l = s.inverseKinematics(T);
              r.max_stroke_use_m = std::max(r.max_stroke_use_m, (l - s.stroke().nominal_length).cwiseAbs().maxCoeff());
              if (!s.withinStroke(l)) ++r.outside_stroke;
              const auto J = scaledJacobian(s, T);
              const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(J);
              r.min_sigma = std::min(r.min_sigma, svd.singularValues()[5]);
              r.max_sigma = std::max(r.max_sigma, svd.singularValues()[0]);
              if (J.determinant() * det0 <= 0.0) r.det_sign_constant = false;
              r.min_clearance_m = std::min(r.min_clearance_m, ptm_analysis::minStringClearance(g, T));
            }

  // Newton from 20 mm away (random direction), at the nominal pose and at
  // random workspace poses; orientation guess = the nominal orientation.
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  std::normal_distribution<double> Nd(0, 1);
  for (int n = 0; n < 2000; ++n) {
    Transform T = N;
    if (n >= 1000) {
      T = s1WorkspacePose(N, 0.5 * ws.height * U(rng), 0.5 * ws.diameter * std::sqrt(0.5 * (U(rng) + 1)), kPi * U(rng),
                          ws.tilt * U(rng), ws.tilt * U(rng), degToRad(5.0) * U(rng));
    }
    PoseVector guess = poseFromTransform(N);
    guess.p.head<3>() = T.t + Vec3(Nd(rng), Nd(rng), Nd(rng)).normalized() * 0.020;
    const PtmSolution sol = s.forwardKinematics(s.inverseKinematics(T), guess);
    ++r.newton_trials;
    if (sol.ok() && (transformFromPose(sol.pose).t - T.t).norm() < 1e-9 &&
        rotationVector(transformFromPose(sol.pose).R * T.R.transpose()).norm() < 1e-9) {
      ++r.newton_to_truth;
    }
    r.newton_max_iterations = std::max(r.newton_max_iterations, sol.iterations);
  }

  // Yaw range about the file axis at the nominal position.
  auto yawOk = [&](double yaw) {
    const Transform T = s1WorkspacePose(N, 0, 0, 0, 0, 0, yaw);
    if (!s.withinStroke(s.inverseKinematics(T))) return false;
    const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(scaledJacobian(s, T));
    return svd.singularValues()[5] > 0.2 * r.min_sigma;
  };
  const double step = degToRad(0.1);
  for (double y = 0; y < kPi && yawOk(y + step); y += step) r.yaw_max_rad = y + step;
  for (double y = 0; y > -kPi && yawOk(y - step); y -= step) r.yaw_min_rad = y - step;
  return r;
}

void printPtmNominalReport(std::ostream& os, const Transform& N, const PtmNominalReport& r) {
  const PtmGeometry g = ptmPublishedGeometry();
  const PtmStroke st = PtmSolver::strokeAt(g, N, kPtmHalfStroke);
  const Eigen::Matrix4d M = N.matrix();
  os << std::fixed << std::setprecision(4);
  os << "T_B_A nominal (mm):\n";
  for (int i = 0; i < 4; ++i) {
    os << "  ";
    for (int j = 0; j < 4; ++j) os << std::setw(10) << (j == 3 && i < 3 ? M(i, j) * 1e3 : M(i, j));
    os << "\n";
  }
  const Vec3 e = eulerFromRotation(N.R);
  os << std::setprecision(2) << "p nominal: x y z = " << N.t.x() * 1e3 << " " << N.t.y() * 1e3 << " " << N.t.z() * 1e3
     << " mm, phi psi theta = " << radToDeg(e.x()) << " " << radToDeg(e.y()) << " " << radToDeg(e.z()) << " deg\n";
  os << "nominal string lengths (mm):";
  for (int i = 0; i < 6; ++i) os << " " << st.nominal_length[i] * 1e3;
  os << "\n";
  os << "S1 workspace grid (cylinder h 28 mm x d 13 mm, roll/pitch +-10 deg, yaw +-5 deg): " << r.workspace_poses
     << " poses\n";
  os << "  outside the +-19 mm stroke: " << r.outside_stroke << "; max stroke use " << r.max_stroke_use_m * 1e3
     << " mm\n";
  os << std::setprecision(4) << "  dl/dp singular values (angles x 20 mm/rad): min " << r.min_sigma << ", max "
     << r.max_sigma << ", worst condition " << r.max_sigma / r.min_sigma << "\n";
  os << "  det(dl/dp) keeps its sign over the grid (no singular surface inside): "
     << (r.det_sign_constant ? "yes" : "no") << "\n";
  os << std::setprecision(2) << "  min string-string clearance: " << r.min_clearance_m * 1e3 << " mm\n";
  os << "Newton from 20 mm away: " << r.newton_to_truth << " / " << r.newton_trials
     << " landed on the true pose (half at the nominal, half at random S1 poses); max iterations "
     << r.newton_max_iterations << "\n";
  os << "yaw about the file axis at the nominal position (stroke kept, sigma > 0.2 x min): " << radToDeg(r.yaw_min_rad)
     << " .. " << radToDeg(r.yaw_max_rad) << " deg\n";
}

}  // namespace dentibot::tools
