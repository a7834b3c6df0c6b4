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
#include "ptm_nominal_report.h"

using namespace dentibot::control;

namespace {

const char* kUsage = R"(usage: dentibot-calc COMMAND [ARGS]

Commands (angles in degrees, lengths in millimetres):
  fk q1 q2 q3 q4 q5 q6
      Meca500 (nominal R3 geometry) flange pose in the base frame: position
      (mm), orientation as mobile XYZ Euler angles (deg, R = Rx Ry Rz, as the
      robot reports) and the 4x4 matrix T_G_R (translation in mm).
  jacobian q1 q2 q3 q4 q5 q6
      Geometric Jacobian of the flange origin in the base frame. Rows vx vy vz
      (mm/s per deg/s) then wx wy wz (deg/s per deg/s); columns joints 1..6.
  ptm-ik x y z roll pitch yaw
      The six PTM string lengths (mm) for the pose of the anchor frame {A} in
      the PTM base {B}: position (mm), roll/pitch/yaw = phi/psi/theta (deg,
      R = Rx Ry Rz); stroke use against the nominal lengths.
  ptm-fk l1 l2 l3 l4 l5 l6 [--guess x y z roll pitch yaw]
      Pose of {A} in {B} from six string lengths by Newton-Raphson, started at
      the guess (default: the nominal pose). Prints pose, solver status,
      iterations and residual. Exit status 3 when the solver did not converge.
  ptm-nominal [--seed N]
      The PTM nominal pose and the numbers that justify it (stroke use,
      conditioning, clearance, Newton from 20 mm) over the S1 workspace.
  --help
      This text.

Exit status: 0 ok, 2 bad input, 3 solver did not converge.
)";

[[noreturn]] void fail(const std::string& msg) {
  std::cerr << "dentibot-calc: " << msg << "\n(see dentibot-calc --help)\n";
  std::exit(2);
}

double parseNumber(const std::string& s, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) fail(std::string("bad ") + what + " '" + s + "'");
  return v;
}

std::vector<double> parseN(const std::vector<std::string>& args, std::size_t first, std::size_t n, const char* what) {
  if (args.size() < first + n) fail(std::string("expected ") + std::to_string(n) + " " + what);
  std::vector<double> v;
  for (std::size_t i = 0; i < n; ++i) v.push_back(parseNumber(args[first + i], what));
  return v;
}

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
  return PtmSolver(g, PtmSolver::strokeAt(g, ptmNominalPose(), 0.019), PtmSolverConfig{});
}

int cmdFk(const std::vector<std::string>& a) {
  if (a.size() != 7) fail("fk takes 6 joint angles");
  const JointVector q = jointsDeg(parseN(a, 1, 6, "joint angle"));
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

int cmdJacobian(const std::vector<std::string>& a) {
  if (a.size() != 7) fail("jacobian takes 6 joint angles");
  const JointVector q = jointsDeg(parseN(a, 1, 6, "joint angle"));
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

int cmdPtmIk(const std::vector<std::string>& a) {
  if (a.size() != 7) fail("ptm-ik takes x y z roll pitch yaw");
  const PoseVector p = poseFromMmDeg(parseN(a, 1, 6, "pose value"));
  const PtmSolver s = nominalSolver();
  const StringLengths l = s.inverseKinematics(p);
  std::cout << std::fixed << std::setprecision(4) << "lengths_mm";
  for (int i = 0; i < 6; ++i) std::cout << " " << l[i] * 1e3;
  std::cout << "\nstroke_use_mm";
  for (int i = 0; i < 6; ++i) std::cout << " " << (l[i] - s.stroke().nominal_length[i]) * 1e3;
  std::cout << "\nwithin_stroke " << (s.withinStroke(l) ? "yes" : "no") << "\n";
  return 0;
}

int cmdPtmFk(const std::vector<std::string>& a) {
  if (a.size() != 7 && a.size() != 14) fail("ptm-fk takes 6 lengths and optionally --guess with 6 values");
  const std::vector<double> lv = parseN(a, 1, 6, "length");
  StringLengths l;
  for (int i = 0; i < 6; ++i) l[i] = lv[static_cast<std::size_t>(i)] * 1e-3;
  PoseVector guess = poseFromTransform(ptmNominalPose());
  if (a.size() == 14) {
    if (a[7] != "--guess") fail("unknown option '" + a[7] + "'");
    guess = poseFromMmDeg(parseN(a, 8, 6, "guess value"));
  }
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

int cmdPtmNominal(const std::vector<std::string>& a) {
  std::uint32_t seed = 1;
  if (a.size() == 3 && a[1] == "--seed") {
    seed = static_cast<std::uint32_t>(parseNumber(a[2], "seed"));
  } else if (a.size() != 1) {
    fail("ptm-nominal takes only --seed N");
  }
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
  std::vector<std::string> a(argv + 1, argv + argc);
  if (a.empty()) fail("no command");
  const std::string& c = a[0];
  if (c == "--help" || c == "-h" || c == "help") {
    std::cout << kUsage;
    return 0;
  }
  if (c == "fk") return cmdFk(a);
  if (c == "jacobian") return cmdJacobian(a);
  if (c == "ptm-ik") return cmdPtmIk(a);
  if (c == "ptm-fk") return cmdPtmFk(a);
  if (c == "ptm-nominal") return cmdPtmNominal(a);
  fail("unknown command '" + c + "'");
}
