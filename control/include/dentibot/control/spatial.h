// Spatial types of the control core: rigid transforms, twists, wrenches and
// the 6-vector pose p = (x, y, z, phi, psi, theta).
//
// Units: metres, radians, newtons, newton-metres, seconds.
// Naming: T_A_B is the pose of frame {B} expressed in frame {A}
// (p_A = T_A_B * p_B); R_A_B, t_A_B are its parts. A twist or wrench carries
// the frame it is expressed in and the point it refers to in its name
// (twist_F: at the origin of {F}, components in {F}).
//
// Euler convention (one, everywhere): mobile XYZ, R = Rx(phi) * Ry(psi) * Rz(theta),
// the convention the Meca500 uses for its reported poses. theta is the spin
// about the final z axis (for {F}: the file's own axis).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dentibot::control {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// Rigid transform T_A_B = (R_A_B, t_A_B).
struct Transform {
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();

  static Transform identity() { return Transform{}; }
  static Transform fromParts(const Mat3& R_in, const Vec3& t_in) {
    Transform T;
    T.R = R_in;
    T.t = t_in;
    return T;
  }
  // Composition: T_A_C = T_A_B * T_B_C.
  Transform operator*(const Transform& other) const { return fromParts(R * other.R, R * other.t + t); }
  // T_B_A from T_A_B.
  Transform inverse() const { return fromParts(R.transpose(), -(R.transpose() * t)); }
  // A point given in {B} expressed in {A}.
  Vec3 apply(const Vec3& p_B) const { return R * p_B + t; }
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    M.topLeftCorner<3, 3>() = R;
    M.topRightCorner<3, 1>() = t;
    return M;
  }
};

// Velocity of a frame: linear velocity of the named point and angular velocity.
struct Twist {
  Vec3 v = Vec3::Zero();  // m/s
  Vec3 w = Vec3::Zero();  // rad/s
  Vec6 vector() const {
    Vec6 x;
    x << v, w;
    return x;
  }
  static Twist fromVector(const Vec6& x) { return Twist{x.head<3>(), x.tail<3>()}; }
};

// Force and moment about the named point.
struct Wrench {
  Vec3 f = Vec3::Zero();    // N
  Vec3 tau = Vec3::Zero();  // N*m
  Vec6 vector() const {
    Vec6 x;
    x << f, tau;
    return x;
  }
  static Wrench fromVector(const Vec6& x) { return Wrench{x.head<3>(), x.tail<3>()}; }
};

// 6-vector pose p = (x, y, z, phi, psi, theta) with R = Rx(phi) Ry(psi) Rz(theta).
struct PoseVector {
  Vec6 p = Vec6::Zero();

  double x() const { return p[0]; }
  double y() const { return p[1]; }
  double z() const { return p[2]; }
  double phi() const { return p[3]; }
  double psi() const { return p[4]; }
  double theta() const { return p[5]; }
  Vec3 position() const { return p.head<3>(); }
  Vec3 angles() const { return p.tail<3>(); }
};

Mat3 rotX(double angle);
Mat3 rotY(double angle);
Mat3 rotZ(double angle);

// R = Rx(phi) Ry(psi) Rz(theta).
Mat3 rotationFromEuler(double phi, double psi, double theta);
// Inverse of rotationFromEuler; psi in [-pi/2, pi/2]. At psi = +-pi/2
// (gimbal lock) theta is set to 0 and phi carries the whole rotation.
Vec3 eulerFromRotation(const Mat3& R);

Transform transformFromPose(const PoseVector& pose);
PoseVector poseFromTransform(const Transform& T);

// Rotation vector (axis * angle, angle in [0, pi]) of R, and its inverse.
Vec3 rotationVector(const Mat3& R);
Mat3 rotationFromVector(const Vec3& rv);

// The quaternion distance of two rotations, arccos |q_a . q_b| (rad, in
// [0, pi/2]; Huynh's Phi_3, "Metrics for 3D rotations", J Math Imaging Vis
// 35, 2009). It is half the geodesic angle |rotationVector(R_a R_b^T)|.
double quaternionDistance(const Mat3& R_a, const Mat3& R_b);

// Skew-symmetric matrix: skew(a) * b = a x b.
inline Mat3 skew(const Vec3& a) {
  Mat3 S;
  S << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return S;
}

constexpr double kPi = 3.14159265358979323846;
constexpr double degToRad(double deg) { return deg * kPi / 180.0; }
constexpr double radToDeg(double rad) { return rad * 180.0 / kPi; }

}  // namespace dentibot::control
