// Mounting angles <-> R_e conversions.
#include "vcalib/estimator/mounting.h"

#include <algorithm>
#include <cmath>

namespace vcalib {
namespace {
constexpr double kDeg = M_PI / 180.0;
}

Eigen::Matrix3d cameraAxesB() {
  Eigen::Matrix3d B;
  B << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  return B;
}

Eigen::Matrix3d rotationFromMounting(const MountingAngles& a) {
  const Eigen::Matrix3d R_CtoV = (Eigen::AngleAxisd(a.yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(a.pitch_deg * kDeg, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(a.roll_deg * kDeg, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix() *
                                 cameraAxesB().transpose();
  return R_CtoV.transpose();
}

MountingAngles mountingFromRotation(const Eigen::Matrix3d& R_VtoC) {
  const Eigen::Matrix3d M = R_VtoC.transpose() * cameraAxesB();  // Rz Ry Rx
  MountingAngles a;
  a.pitch_deg = std::asin(std::clamp(-M(2, 0), -1.0, 1.0)) / kDeg;
  a.yaw_deg = std::atan2(M(1, 0), M(0, 0)) / kDeg;
  a.roll_deg = std::atan2(M(2, 1), M(2, 2)) / kDeg;
  return a;
}

double rotationAngleDeg(const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb) {
  // Via the quaternion: accurate near zero, unlike acos of the trace.
  return Eigen::AngleAxisd(Eigen::Matrix3d(Ra.transpose() * Rb)).angle() / kDeg;
}

}  // namespace vcalib
