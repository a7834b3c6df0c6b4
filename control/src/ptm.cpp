#include "dentibot/control/ptm.h"

#include <Eigen/LU>
#include <cmath>

namespace dentibot::control {

PtmGeometry ptmPublishedGeometry() {
  PtmGeometry g;
  const double mm = 1e-3;
  g.a_A = {Vec3(-1.51, -9.55, -10.36) * mm, Vec3(-0.17, -3.64, -5.76) * mm, Vec3(1.24, -16.37, -6.91) * mm,
           Vec3(-1.51, 8.10, -8.47) * mm,   Vec3(-0.06, 12.38, -4.20) * mm, Vec3(-0.41, 4.25, -4.70) * mm};
  g.b_B = {Vec3(29.73, 34.78, 12.41) * mm,  Vec3(29.73, 35.22, 45.59) * mm,  Vec3(29.73, 44.78, 31.41) * mm,
           Vec3(29.73, -35.22, 12.41) * mm, Vec3(29.73, -45.22, 31.41) * mm, Vec3(29.73, -34.78, 45.59) * mm};
  return g;
}

Transform ptmNominalPose() {
  // {A} turned so that a1..a3 face b1..b3 (about 180 deg about z) and tilted so
  // that no singular configuration lies within the S1 cylinder with +-10 deg
  // roll/pitch; origin 21 mm behind and 5 mm below the origin of {B}.
  // Justification and the numbers behind it: docs/ptm-nominal-pose.md
  // (`dentibot-calc ptm-nominal`).
  return Transform::fromParts(rotZ(degToRad(207.0)) * rotY(degToRad(-43.0)) * rotX(degToRad(-39.0)),
                              Vec3(-0.021, 0.0, -0.005));
}

const char* toString(PtmStatus status) {
  switch (status) {
    case PtmStatus::kConverged: return "converged";
    case PtmStatus::kIterationLimit: return "iteration-limit";
    case PtmStatus::kSingular: return "singular";
    case PtmStatus::kOutOfStroke: return "out-of-stroke";
    case PtmStatus::kInvalidInput: return "invalid-input";
  }
  return "unknown";
}

PtmSolver::PtmSolver(const PtmGeometry& geometry, const PtmStroke& stroke, const PtmSolverConfig& config)
    : geometry_(geometry), stroke_(stroke), config_(config) {}

PtmStroke PtmSolver::strokeAt(const PtmGeometry& geometry, const Transform& T_B_A_nominal, double half_stroke) {
  PtmStroke s;
  s.half_stroke = half_stroke;
  for (int i = 0; i < kPtmStrings; ++i) {
    const auto k = static_cast<std::size_t>(i);
    s.nominal_length[i] = (T_B_A_nominal.apply(geometry.a_A[k]) - geometry.b_B[k]).norm();
  }
  return s;
}

StringLengths PtmSolver::inverseKinematics(const Transform& T_B_A) const {
  StringLengths l;
  for (int i = 0; i < kPtmStrings; ++i) {
    const auto k = static_cast<std::size_t>(i);
    l[i] = (T_B_A.apply(geometry_.a_A[k]) - geometry_.b_B[k]).norm();
  }
  return l;
}

StringLengths PtmSolver::inverseKinematics(const PoseVector& pose) const {
  return inverseKinematics(transformFromPose(pose));
}

PtmJacobian PtmSolver::lengthJacobian(const PoseVector& pose, StringLengths* lengths) const {
  const Mat3 Rx = rotX(pose.phi()), Ry = rotY(pose.psi()), Rz = rotZ(pose.theta());
  // Derivatives of the elementary rotations: dRx/dphi = Rx * [ex]x, etc.
  const Mat3 dRx = Rx * skew(Vec3::UnitX());
  const Mat3 dRy = Ry * skew(Vec3::UnitY());
  const Mat3 dRz = Rz * skew(Vec3::UnitZ());
  const Mat3 R = Rx * Ry * Rz;
  const Mat3 dR_dphi = dRx * Ry * Rz;
  const Mat3 dR_dpsi = Rx * dRy * Rz;
  const Mat3 dR_dtheta = Rx * Ry * dRz;
  const Vec3 t = pose.position();

  PtmJacobian J;
  for (int i = 0; i < kPtmStrings; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Vec3& a = geometry_.a_A[k];
    const Vec3 s = R * a + t - geometry_.b_B[k];
    const double l = s.norm();
    if (lengths != nullptr) (*lengths)[i] = l;
    const Vec3 u = s / l;
    J.block<1, 3>(i, 0) = u.transpose();
    J(i, 3) = u.dot(dR_dphi * a);
    J(i, 4) = u.dot(dR_dpsi * a);
    J(i, 5) = u.dot(dR_dtheta * a);
  }
  return J;
}

bool PtmSolver::withinStroke(const StringLengths& lengths) const {
  for (int i = 0; i < kPtmStrings; ++i) {
    if (std::fabs(lengths[i] - stroke_.nominal_length[i]) > stroke_.half_stroke) return false;
  }
  return true;
}

PtmSolution PtmSolver::forwardKinematics(const StringLengths& measured, const PoseVector& guess) const {
  PtmSolution sol;
  sol.pose = guess;
  if (!measured.allFinite() || !guess.p.allFinite()) {
    sol.status = PtmStatus::kInvalidInput;
    return sol;
  }
  if (!withinStroke(measured)) {
    sol.status = PtmStatus::kOutOfStroke;
    return sol;
  }

  Vec6 col_scale;
  col_scale << 1.0, 1.0, 1.0, config_.angle_scale, config_.angle_scale, config_.angle_scale;

  PoseVector p = guess;
  for (int iter = 0;; ++iter) {
    StringLengths l;
    const PtmJacobian J = lengthJacobian(p, &l);
    const StringLengths dl = measured - l;
    sol.residual = dl.norm();
    sol.iterations = iter;
    sol.pose = p;
    if (sol.residual < config_.tolerance) {
      sol.status = PtmStatus::kConverged;
      return sol;
    }
    if (iter >= config_.max_iterations) {
      sol.status = PtmStatus::kIterationLimit;
      return sol;
    }
    // Scale the angle columns to lengths so the conditioning is unit-free.
    PtmJacobian Js = J;
    for (int c = 3; c < 6; ++c) Js.col(c) /= col_scale[c];
    const Eigen::PartialPivLU<PtmJacobian> lu(Js);
    // The pivots bound the conditioning cheaply; the full reciprocal
    // condition estimate is computed only when they look suspicious.
    const auto u = lu.matrixLU().diagonal().cwiseAbs();
    const double pivot_ratio = u.minCoeff() / u.maxCoeff();
    sol.rcond = pivot_ratio < 1e3 * config_.singular_rcond ? lu.rcond() : pivot_ratio;
    if (!(sol.rcond > config_.singular_rcond)) {
      sol.status = PtmStatus::kSingular;
      return sol;
    }
    Vec6 step = lu.solve(dl);
    for (int c = 3; c < 6; ++c) step[c] /= col_scale[c];
    // Bound the step (a damped start from far guesses; inactive near the solution).
    const double ts = step.head<3>().norm() / config_.max_step_translation;
    const double rs = step.tail<3>().norm() / config_.max_step_rotation;
    const double s = std::fmax(ts, rs);
    if (s > 1.0) step /= s;
    p.p += step;
  }
}

PtmStroke ptmPublishedStroke() { return PtmSolver::strokeAt(ptmPublishedGeometry(), ptmNominalPose(), kPtmHalfStroke); }

}  // namespace dentibot::control
