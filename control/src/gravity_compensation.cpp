#include "dentibot/control/gravity_compensation.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

namespace dentibot::control {
namespace {

using Mat7 = Eigen::Matrix<double, 7, 7>;
using Vec7 = Eigen::Matrix<double, 7, 1>;

// Smallest eigenvalue of a normal matrix after unit-diagonal (Jacobi) scaling:
// a scale-free measure of how well the samples excite every parameter.
// One solver for both sizes: a 6x6 matrix is padded with a unit diagonal
// entry, which adds the eigenvalue 1 and leaves the smallest one as it is
// (a unit-diagonal matrix has trace N, so its smallest eigenvalue is <= 1).
double scaledMinEigen7(const Mat7& M) {
  Vec7 d = M.diagonal();
  for (int i = 0; i < 7; ++i) {
    if (!(d[i] > 0.0)) return 0.0;
    d[i] = 1.0 / std::sqrt(d[i]);
  }
  const Mat7 S = d.asDiagonal() * M * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Mat7> eig(S, Eigen::EigenvaluesOnly);
  return eig.eigenvalues()[0];
}

double scaledMinEigen(const Mat7& M) { return scaledMinEigen7(M); }

double scaledMinEigen(const Eigen::Matrix<double, 6, 6>& M) {
  Mat7 padded = Mat7::Identity();
  padded.topLeftCorner<6, 6>() = M;
  return scaledMinEigen7(padded);
}

constexpr double kMinScaledEigen = 1e-6;

}  // namespace

Mat3 GravityParams::R_R_S() const { return R_R_S_nominal * rotZ(mount_angle); }

const char* toString(GravityIdStatus status) {
  switch (status) {
    case GravityIdStatus::kOk: return "ok";
    case GravityIdStatus::kTooFewSamples: return "too-few-samples";
    case GravityIdStatus::kDegenerate: return "degenerate";
    case GravityIdStatus::kNotConverged: return "not-converged";
    case GravityIdStatus::kInvalidInput: return "invalid-input";
  }
  return "unknown";
}

GravityIdentification identifyGravity(std::span<const GravitySample> samples, const Mat3& R_R_S_nominal) {
  GravityIdentification out;
  out.params.R_R_S_nominal = R_R_S_nominal;
  if (samples.size() < 3) {
    out.status = GravityIdStatus::kTooFewSamples;
    return out;
  }
  for (const auto& s : samples) {
    if (!s.R_G_R.allFinite() || !s.raw_S.vector().allFinite()) return out;
  }

  // --- Start: gravity along -z_G with magnitude m, unknown angle beta. With
  // v = R_nom^T R_G_R^T (0,0,-1):  f0 = m Rz(-beta) v + b is linear in
  // (c, s, m, b) = (m cos beta, m sin beta, m, b).
  Eigen::Matrix<double, 6, 6> N0 = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> r0 = Eigen::Matrix<double, 6, 1>::Zero();
  for (const auto& s : samples) {
    const Vec3 v = R_R_S_nominal.transpose() * s.R_G_R.transpose() * Vec3(0.0, 0.0, -1.0);
    Eigen::Matrix<double, 3, 6> A;
    A << v.x(), v.y(), 0.0, 1.0, 0.0, 0.0,  //
        v.y(), -v.x(), 0.0, 0.0, 1.0, 0.0,   //
        0.0, 0.0, v.z(), 0.0, 0.0, 1.0;
    N0 += A.transpose() * A;
    r0 += A.transpose() * s.raw_S.f;
  }
  if (scaledMinEigen(N0) < kMinScaledEigen) {
    out.status = GravityIdStatus::kDegenerate;
    return out;
  }
  const Eigen::Matrix<double, 6, 1> x0 = N0.ldlt().solve(r0);
  double beta = std::atan2(x0[1], x0[0]);
  Vec3 w = Vec3(0.0, 0.0, -x0[2]);
  Vec3 bf = x0.tail<3>();

  // --- Gauss-Newton on (w_G, beta, b_f).
  double rms = 0.0;
  bool converged = false;
  for (int iter = 0; iter < 30; ++iter) {
    Mat7 N = Mat7::Zero();
    Vec7 g = Vec7::Zero();
    double sum2 = 0.0;
    const Mat3 Rz_T = rotZ(beta).transpose();
    for (const auto& s : samples) {
      const Mat3 R_S_G = Rz_T * R_R_S_nominal.transpose() * s.R_G_R.transpose();
      const Vec3 gS = R_S_G * w;
      const Vec3 r = s.raw_S.f - (gS + bf);
      Eigen::Matrix<double, 3, 7> Jm;
      Jm.block<3, 3>(0, 0) = R_S_G;
      Jm.col(3) = -Vec3::UnitZ().cross(gS);
      Jm.block<3, 3>(0, 4) = Mat3::Identity();
      N += Jm.transpose() * Jm;
      g += Jm.transpose() * r;
      sum2 += r.squaredNorm();
    }
    rms = std::sqrt(sum2 / static_cast<double>(3 * samples.size()));
    out.iterations = iter;
    if (scaledMinEigen(N) < kMinScaledEigen) {
      out.status = GravityIdStatus::kDegenerate;
      return out;
    }
    const Vec7 dx = N.ldlt().solve(g);
    w += dx.head<3>();
    beta += dx[3];
    bf += dx.tail<3>();
    if (dx.head<3>().norm() < 1e-10 * (1.0 + w.norm()) && std::fabs(dx[3]) < 1e-10) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    out.status = GravityIdStatus::kNotConverged;
    return out;
  }
  beta = std::remainder(beta, 2.0 * kPi);
  out.params.w_G = w;
  out.params.mount_angle = beta;
  out.params.force_bias_S = bf;

  // Final force residual with the converged parameters.
  {
    double sum2 = 0.0;
    for (const auto& s : samples) {
      const Mat3 R_S_G = (s.R_G_R * out.params.R_R_S()).transpose();
      sum2 += (s.raw_S.f - (R_S_G * w + bf)).squaredNorm();
    }
    out.rms_force_residual = std::sqrt(sum2 / static_cast<double>(3 * samples.size()));
  }
  (void)rms;

  // --- Torque: tau0 = -[gS]x r + b_tau, linear in (r, b_tau).
  Eigen::Matrix<double, 6, 6> Nt = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> gt = Eigen::Matrix<double, 6, 1>::Zero();
  for (const auto& s : samples) {
    const Vec3 gS = (s.R_G_R * out.params.R_R_S()).transpose() * w;
    Eigen::Matrix<double, 3, 6> A;
    A.block<3, 3>(0, 0) = -skew(gS);
    A.block<3, 3>(0, 3) = Mat3::Identity();
    Nt += A.transpose() * A;
    gt += A.transpose() * s.raw_S.tau;
  }
  if (scaledMinEigen(Nt) < kMinScaledEigen) {
    out.status = GravityIdStatus::kDegenerate;
    return out;
  }
  const Eigen::Matrix<double, 6, 1> xt = Nt.ldlt().solve(gt);
  out.params.centroid_S = xt.head<3>();
  out.params.torque_bias_S = xt.tail<3>();
  {
    double sum2 = 0.0;
    for (const auto& s : samples) {
      const Vec3 gS = (s.R_G_R * out.params.R_R_S()).transpose() * w;
      sum2 += (s.raw_S.tau - (out.params.centroid_S.cross(gS) + out.params.torque_bias_S)).squaredNorm();
    }
    out.rms_torque_residual = std::sqrt(sum2 / static_cast<double>(3 * samples.size()));
  }
  out.status = GravityIdStatus::kOk;
  return out;
}

Wrench compensateGravity(const GravityParams& params, const Wrench& raw_S, const Mat3& R_G_R) {
  const Vec3 gS = (R_G_R * params.R_R_S()).transpose() * params.w_G;
  Wrench out;
  out.f = raw_S.f - params.force_bias_S - gS;
  out.tau = raw_S.tau - params.torque_bias_S - params.centroid_S.cross(gS);
  return out;
}

Wrench wrenchToFrame(const Wrench& wrench_S, const Transform& T_F_S) {
  Wrench out;
  out.f = T_F_S.R * wrench_S.f;
  out.tau = T_F_S.R * wrench_S.tau + T_F_S.t.cross(out.f);
  return out;
}

}  // namespace dentibot::control
