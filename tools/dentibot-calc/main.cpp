// dentibot-calc: a calculator for the bench. Checks a reading by hand with
// the same kinematics the controller runs.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include "dentibot/control/meca500_kinematics.h"
#include "dentibot/control/ptm.h"
#include "dentibot/cli/options.h"
#include "ptm_nominal_report.h"

using namespace dentibot::control;

namespace {

JointVector jointsDeg(const std::vector<double>& v) {
  JointVector q;
  for (int i = 0; i < 6; ++i) q[i] = degToRad(v[static_cast<std::size_t>(i)]);
  return q;
}

void printMatrixMm(const Transform& T) {
  const Eigen::Matrix4d M = T.matrix();
  for (int i = 0; i < 4; ++i) {
    std::cout << "  ";
    for (int j = 0; j < 4; ++j) std::cout << std::setw(12) << (j == 3 && i < 3 ? M(i, j) * 1e3 : M(i, j));
    std::cout << "\n";
  }
}

PoseVector poseFromMmDeg(const std::vector<double>& v) {
  PoseVector p;
  p.p << v[0] * 1e-3, v[1] * 1e-3, v[2] * 1e-3, degToRad(v[3]), degToRad(v[4]), degToRad(v[5]);
  return p;
}

void printPose(const PoseVector& p) {
  std::cout << "position_mm " << p.x() * 1e3 << " " << p.y() * 1e3 << " " << p.z() * 1e3 << "\n"
            << "roll_pitch_yaw_deg " << radToDeg(p.phi()) << " " << radToDeg(p.psi()) << " " << radToDeg(p.theta())
            << "\n";
}

PtmSolver nominalSolver() {
  const PtmGeometry g = ptmPublishedGeometry();
  return PtmSolver(g, PtmSolver::strokeAt(g, ptmNominalPose(), kPtmHalfStroke), PtmSolverConfig{});
}

int cmdFk(const std::vector<double>& v) {
  const JointVector q = jointsDeg(v);
  const ArmModel arm = meca500R3Nominal();
  if (!withinJointLimits(arm, q)) std::cerr << "warning: outside the Meca500 R3 joint ranges\n";
  const Transform T = forwardKinematics(arm, q);
  const Vec3 e = eulerFromRotation(T.R);
  std::cout << std::fixed << std::setprecision(4);
  std::cout << "position_mm " << T.t.x() * 1e3 << " " << T.t.y() * 1e3 << " " << T.t.z() * 1e3 << "\n";
  std::cout << "euler_xyz_deg " << radToDeg(e.x()) << " " << radToDeg(e.y()) << " " << radToDeg(e.z()) << "\n";
  std::cout << "T_G_R (mm):\n";
  printMatrixMm(T);
  return 0;
}

int cmdJacobian(const std::vector<double>& v) {
  const JointVector q = jointsDeg(v);
  const ArmJacobian J = flangeJacobian(meca500R3Nominal(), q);
  // Linear rows: m/s per rad/s -> mm/s per deg/s; angular rows are unit-free.
  const double lin = 1e3 * kPi / 180.0;
  std::cout << std::fixed << std::setprecision(6);
  const char* rows[] = {"vx", "vy", "vz", "wx", "wy", "wz"};
  for (int i = 0; i < 6; ++i) {
    std::cout << rows[i];
    for (int j = 0; j < 6; ++j) std::cout << std::setw(12) << (i < 3 ? J(i, j) * lin : J(i, j));
    std::cout << "\n";
  }
  return 0;
}

int cmdPtmIk(const std::vector<double>& v) {
  const PoseVector p = poseFromMmDeg(v);
  const PtmSolver s = nominalSolver();
  const StringLengths l = s.inverseKinematics(p);
  std::cout << std::fixed << std::setprecision(4) << "lengths_mm";
  for (int i = 0; i < 6; ++i) std::cout << " " << l[i] * 1e3;
  std::cout << "\nstroke_use_mm";
  for (int i = 0; i < 6; ++i) std::cout << " " << (l[i] - s.stroke().nominal_length[i]) * 1e3;
  std::cout << "\nwithin_stroke " << (s.withinStroke(l) ? "yes" : "no") << "\n";
  return 0;
}

int cmdPtmFk(const std::vector<double>& lv, const std::vector<double>& guess_v) {
  StringLengths l;
  for (int i = 0; i < 6; ++i) l[i] = lv[static_cast<std::size_t>(i)] * 1e-3;
  PoseVector guess = poseFromTransform(ptmNominalPose());
  if (!guess_v.empty()) guess = poseFromMmDeg(guess_v);
  const PtmSolution sol = nominalSolver().forwardKinematics(l, guess);
  std::cout << std::fixed << std::setprecision(6);
  printPose(sol.pose);
  std::cout << "status " << toString(sol.status) << "\niterations " << sol.iterations << "\n"
            << std::scientific << std::setprecision(3) << "residual_mm " << sol.residual * 1e3 << "\n";
  if (!sol.ok()) {
    std::cerr << "dentibot-calc: solver did not converge (" << toString(sol.status)
              << "); the pose above is its last iterate, not a measurement\n";
    return 3;
  }
  return 0;
}

int cmdPtmNominal(std::uint32_t seed) {
  const Transform N = ptmNominalPose();
  dentibot::tools::printPtmNominalReport(std::cout, N, dentibot::tools::evaluatePtmNominal(N, seed));
  // The simplest alternative: the same position with only the 180 deg turn.
  const Transform U = Transform::fromParts(rotZ(kPi), N.t);
  std::cout << "\nfor comparison, the untilted pose Rz(180 deg) at the same position:\n";
  dentibot::tools::printPtmNominalReport(std::cout, U, dentibot::tools::evaluatePtmNominal(U, seed));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dentibot-calc: the bench calculator, with the controller's own kinematics (angles in degrees, lengths in mm)",
               "dentibot-calc"};
  app.require_subcommand(1);
  app.footer("Exit status: 0 ok, 2 bad input, 3 the PTM solver did not converge.");
  const CLI::Validator number = dentibot::cli::Number(-1e6, 1e6);
  std::vector<double> q, pose, lengths, guess;
  std::uint32_t seed = 1;
  CLI::App* fk = app.add_subcommand("fk", "Meca500 (nominal R3) flange pose in the base frame: position (mm), mobile XYZ "
                                          "Euler angles (deg, R = Rx Ry Rz, as the robot reports), the 4x4 T_G_R (mm)");
  fk->add_option("Q", q, "six joint angles, deg")->expected(6)->required()->check(number);
  CLI::App* jac = app.add_subcommand("jacobian", "geometric Jacobian of the flange origin in the base frame: rows vx vy vz "
                                                 "(mm/s per deg/s) then wx wy wz (deg/s per deg/s), columns joints 1..6");
  jac->add_option("Q", q, "six joint angles, deg")->expected(6)->required()->check(number);
  CLI::App* ik = app.add_subcommand("ptm-ik", "the six PTM string lengths (mm) for the pose of {A} in {B}, and the stroke use");
  ik->add_option("POSE", pose, "x y z (mm) roll pitch yaw (deg, R = Rx Ry Rz)")->expected(6)->required()->check(number);
  CLI::App* pfk = app.add_subcommand("ptm-fk", "pose of {A} in {B} from six string lengths by Newton-Raphson: pose, status, "
                                               "iterations, residual");
  pfk->add_option("L", lengths, "six string lengths, mm")->expected(6)->required()->check(number);
  pfk->add_option("--guess", guess, "start pose x y z roll pitch yaw (default: the nominal pose)")->expected(6)->check(number);
  CLI::App* nominal = app.add_subcommand("ptm-nominal", "the PTM nominal pose and the numbers that justify it over S1");
  dentibot::cli::addSeed(*nominal, seed);
  return dentibot::cli::runProgram(app, argc, argv, [&]() -> int {
    if (*fk) return cmdFk(q);
    if (*jac) return cmdJacobian(q);
    if (*ik) return cmdPtmIk(pose);
    if (*pfk) return cmdPtmFk(lengths, guess);
    return cmdPtmNominal(seed);
  });
}
