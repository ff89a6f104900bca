// Mounting angles (yaw, pitch, roll) <-> R_e (vehicle ISO 8855 -> camera OpenCV), per
// docs/architecture.md.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vcalib {

/// Human-readable mounting: camera axes in VCS = Rz(yaw) Ry(pitch) Rx(roll) B^T.
struct MountingAngles {
  double yaw_deg = 0.0;    ///< +90 looks left
  double pitch_deg = 0.0;  ///< +10 looks 10 degrees down
  double roll_deg = 0.0;   ///< + turns the camera clockwise seen from behind it
};

/// The nominal mounting: initial guess and reference.
struct Mounting {
  MountingAngles angles;
  double height_m = 1.2;  ///< camera centre above the road, m
};

/// B maps VCS axes to camera axes for the level forward camera: R_e(0,0,0) = B.
Eigen::Matrix3d cameraAxesB();
/// R_e = (Rz(yaw) Ry(pitch) Rx(roll) B^T)^T, maps VCS to CCS.
Eigen::Matrix3d rotationFromMounting(const MountingAngles& angles);
/// Inverse of rotationFromMounting (pitch in [-90, 90]).
MountingAngles mountingFromRotation(const Eigen::Matrix3d& R_VtoC);
/// Angle of Ra^T Rb, degrees.
double rotationAngleDeg(const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb);

}  // namespace vcalib
