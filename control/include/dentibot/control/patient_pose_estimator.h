// The tooth's pose and velocity in the world: a Kalman filter that fuses the
// PTM's pose (T_B_A from the strings), the arm's kinematics (T_G_B from the
// encoders, taken as exact) and a constant-velocity motion model of the jaw.
//
// State, in the ground frame {G}: the tooth's pose T_G_P = (R, t) and its
// velocity (v, w), with an error state of 12
//   delta = (dt, dtheta, dv, dw),   t = t^ + dt,  R = Exp(dtheta) R^,
// (world-frame perturbations). Motion model: constant velocity driven by
// white acceleration of spectral density q_a (translation) and q_alpha
// (rotation), per axis
//   Q = q [dt^3/3  dt^2/2; dt^2/2  dt].
// Measurement: z = T_G_B * T_B_A(PTM) * T_A_P, residual
//   y = (t_z - t^, Log(R_z R^^T)),   H = [I6 0].
// Its covariance comes from the strings: each pot reads its length with a
// variance sigma_l^2 (its resolution as uniform quantisation and its noise,
// PatientPoseEstimatorConfig), and the PTM maps length errors to pose errors
// through its Jacobian, dl = J_tw (dt_B, dtheta_B) (ptmTwistJacobian), so
//   Sigma_B = sigma_l^2 (J_tw^T J_tw)^-1
// for the left perturbation of T_B_A in {B}, carried to the tooth's origin
// and into {G} by the fixed lever T_A_P and the arm's R_G_B
// (toothPoseCovariance). Where the PTM is poorly conditioned (its rotation
// about some axes) the measurement is weighed less, and the motion model
// carries more of the estimate.
//
// Or (StringMeasurement::kStringCells) each string on its own: a pot reads
// its length plus its noise rounded to its step, so the reading r says the
// length lies in the cell [r - q/2, r + q/2] up to the noise; the
// correction takes, string after string, the posterior of the predicted
// length given that cell (cellPosterior) and moves the state with it
// through the string's row of stringToothJacobian.
//
// The normalised innovation squared y^T S^-1 y (S = H P H^T + R_z) of each
// update is kept: a chi-square variable with 6 degrees of freedom while the
// jaw moves as the model says and the strings read as assumed.
//
// Fixed size, no heap, no exceptions. Units: m, rad, s.
#pragma once

#include <Eigen/Core>

#include "dentibot/control/ptm.h"
#include "dentibot/control/spatial.h"

namespace dentibot::control {

// dl_i / d(dt_B, dtheta_B) for the left perturbation T_B_A -> (Exp(dtheta) R,
// t + dt): row i = [u_i^T, ((R a_i) x u_i)^T], u_i the unit vector from b_i
// to the anchor point R a_i + t.
PtmJacobian ptmTwistJacobian(const PtmGeometry& geometry, const Transform& T_B_A);

// Covariance of the PTM's pose error (dt_B, dtheta_B) for independent string
// errors of variance sigma_l^2 (first order): sigma_l^2 (J^T J)^-1. Returns
// false (and leaves *covariance alone) where J is singular.
bool ptmPoseCovariance(const PtmGeometry& geometry, const Transform& T_B_A, double sigma_l, Mat6* covariance);

// That covariance carried to the tooth's origin (T_A_P) and into {G}
// (R_G_B): the covariance of the world-frame error (dt, dtheta) of
// T_G_P = T_G_B T_B_A T_A_P.
Mat6 toothPoseCovariance(const Mat6& covariance_B, const Transform& T_G_B, const Transform& T_B_A,
                         const Transform& T_A_P);

// How the estimator reads the strings.
enum class StringMeasurement {
  // The PTM's solved pose, its covariance from string_sigma through the
  // PTM's Jacobian.
  kPtmPose,
  // Each string on its own, as the cell its pot's quantiser put it in: the
  // reading r says the length plus the pot's noise lay within
  // [r - q/2, r + q/2] (cellPosterior), q = string_resolution. A string
  // then tells the filter little while its length stays inside one cell and
  // much as it crosses into the next, instead of a 0.2 mm step every time
  // it does (the default: docs/pose-estimator.md compares the two).
  kStringCells,
};

// The posterior mean and variance of a scalar l ~ N(mu, s2) given that a
// quantiser read l + n, n ~ N(0, sigma_n^2), as the cell
// [reading - q/2, reading + q/2]: l + n is then N(mu, s2 + sigma_n^2)
// truncated to the cell, and l given l + n is Gaussian with the gain
// g = s2 / (s2 + sigma_n^2). q = 0 is the plain Gaussian update. Returns
// false (and leaves the outputs alone) where the prior puts no mass the
// doubles can hold on the cell (a reading far from the prediction).
bool cellPosterior(double mu, double s2, double reading, double q, double sigma_n, double* mean, double* var);

// d(string lengths) / d(dt, dtheta) of the tooth's world-frame error in
// T_G_P = T_G_B T_B_A T_A_P (the estimator's error state): the PTM's twist
// Jacobian through the inverse of toothPoseCovariance's carry.
Mat6 stringToothJacobian(const PtmGeometry& geometry, const Transform& T_G_B, const Transform& T_B_A,
                         const Transform& T_A_P);

struct PatientPoseEstimatorConfig {
  // One string's length error: the pots' 0.2 mm resolution as uniform
  // quantisation (0.2 / sqrt(12) = 0.058 mm) and their +-0.05 mm noise as
  // uniform (0.05 / sqrt(3) = 0.029 mm), in quadrature: 0.065 mm.
  double string_sigma = 0.065e-3;  // m
  // The jaw's acceleration as white noise of density q = a^2 * 1 s, a the
  // largest acceleration of the published motions (SPEC 11.3): on the
  // slanted circle of 20 mm at 2.5 mm/s a = v^2 / R = 0.31 mm/s^2; the
  // 5 deg sinusoids over the circle's 50 s period, a = A w^2 = 1.4e-3
  // rad/s^2. Larger q follows faster changes of speed with more of the
  // PTM's noise (docs/pose-estimator.md has the sweep); a jerk beyond the
  // model is what the innovation shows.
  double accel_density = 1.0e-7;          // m^2/s^3 ((0.31 mm/s^2)^2 * 1 s)
  double angular_accel_density = 2.0e-6;  // rad^2/s^3 ((1.4e-3 rad/s^2)^2 * 1 s)
  // The velocity's uncertainty at the first measurement: S3's speeds.
  double initial_speed_sigma = 2.5e-3;            // m/s
  double initial_angular_speed_sigma = 0.01745;   // rad/s
  StringMeasurement measurement = StringMeasurement::kStringCells;
  // kStringCells: the pots' step and the noise before their quantiser, its
  // +-0.05 mm uniform as a Gaussian of the same variance (0.05 / sqrt(3)).
  double string_resolution = 0.2e-3;   // m
  double string_noise_sigma = 0.029e-3;  // m
};

// |x| - sigmas * sqrt(x^T C x) / |x|, floored at 0 (0 for x = 0): the norm
// of a vector estimate x with covariance C, lowered by its uncertainty along
// x. Non-finite input gives NaN (a check against a limit then fails safe).
double speedLowerBound(const Vec3& x, const Mat3& covariance, double sigmas);

using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

class PatientPoseEstimator {
 public:
  explicit PatientPoseEstimator(const PtmGeometry& geometry = ptmPublishedGeometry(), const Transform& T_A_P = {},
                                const PatientPoseEstimatorConfig& config = {});

  void reset() { initialised_ = false; }
  // One PTM solution T_B_A, the PTM base's pose T_G_B from the arm, dt after
  // the previous update (the first one initialises at rest), read as the
  // PTM's solved pose whatever the configured measurement (the strings'
  // cells need the lengths: the overload below). Returns false,
  // leaving the estimate as predicted, where the measurement's covariance
  // cannot be formed (a singular PTM Jacobian) or S is not positive
  // definite.
  bool update(const Transform& T_G_B, const Transform& T_B_A, double dt);
  // The same with the string lengths the PTM solved T_B_A from: with
  // StringMeasurement::kStringCells the correction reads the six strings'
  // cells one after the other (T_B_A still initialises the estimate and
  // must be solvable); with kPtmPose the lengths are not used. The NIS is
  // then the sum over the strings of (r - l^)^2 / (H P H^T + q^2/12 +
  // sigma_n^2), each string's reading against its prediction as the
  // correction reached it: chi-square with 6 degrees of freedom as before,
  // to first order.
  bool update(const Transform& T_G_B, const Transform& T_B_A, const StringLengths& lengths, double dt);

  bool initialised() const { return initialised_; }
  const Transform& pose() const { return T_G_P_; }          // T_G_P
  const Vec3& linearVelocity() const { return v_; }         // m/s, of the tooth's origin, in {G}
  const Vec3& angularVelocity() const { return w_; }        // rad/s, in {G}
  const Mat12& covariance() const { return P_; }
  // The speeds the estimate is sure of: |v| less sigmas times the standard
  // deviation of the velocity's estimate along v (sqrt(v^T P_vv v) / |v|),
  // never below 0. A check of these against a limit fires only when the
  // jaw is beyond it by more than the estimate's own uncertainty
  // (speedLowerBound; the supervisor's S3 speeds, docs/pose-estimator.md).
  double linearSpeedLowerBound(double sigmas) const;   // m/s
  double angularSpeedLowerBound(double sigmas) const;  // rad/s
  double lastInnovationNis() const { return nis_; }         // y^T S^-1 y of the last update
  const Mat6& lastMeasurementCovariance() const { return R_z_; }
  const PatientPoseEstimatorConfig& config() const { return cfg_; }

 private:
  bool step(const Transform& T_G_B, const Transform& T_B_A, const StringLengths* lengths, double dt);
  void predict(double dt);
  void applyCorrection(const Vec12& delta);
  // The correction of a predicted state by the six strings' cells.
  bool correctFromStringCells(const Transform& T_G_B, const StringLengths& lengths);

  PtmGeometry geometry_;
  Transform T_A_P_;
  PatientPoseEstimatorConfig cfg_;
  Transform T_G_P_{};
  Vec3 v_ = Vec3::Zero(), w_ = Vec3::Zero();
  Mat12 P_ = Mat12::Identity();
  Mat6 R_z_ = Mat6::Identity();
  double nis_ = 0.0;
  bool initialised_ = false;
};

}  // namespace dentibot::control
