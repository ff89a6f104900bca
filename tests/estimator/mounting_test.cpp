// Tests of the mounting-angle convention against the worked examples of docs/conventions.md.
#include "vcalib/estimator/mounting.h"

#include <gtest/gtest.h>

namespace vcalib {
namespace {

// GIVEN a level forward camera WHEN converted THEN R_e maps VCS forward to the optical axis.
TEST(Mounting, LevelForwardCameraLooksAlongX) {
  const Eigen::Matrix3d R = rotationFromMounting({0, 0, 0});
  EXPECT_TRUE(R.isApprox(cameraAxesB(), 1e-15));
  EXPECT_TRUE((R * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(0, 0, 1)));   // forward -> z
  EXPECT_TRUE((R * Eigen::Vector3d(0, 1, 0)).isApprox(Eigen::Vector3d(-1, 0, 0)));  // left -> -x
  EXPECT_TRUE((R * Eigen::Vector3d(0, 0, 1)).isApprox(Eigen::Vector3d(0, -1, 0)));  // up -> -y
}

TEST(Mounting, Yaw90LooksLeft) {
  const Eigen::Matrix3d R = rotationFromMounting({90, 0, 0});
  // The optical axis (camera z) expressed in VCS is the third row of R_e.
  EXPECT_NEAR(R.row(2).dot(Eigen::Vector3d(0, 1, 0)), 1.0, 1e-12);
}

TEST(Mounting, PositivePitchLooksDown) {
  const Eigen::Matrix3d R = rotationFromMounting({0, 10, 0});
  const Eigen::Vector3d axis_V = R.row(2).transpose();
  EXPECT_NEAR(std::asin(-axis_V.z()) * 180 / M_PI, 10.0, 1e-12);
}

TEST(Mounting, PositiveRollTurnsClockwiseSeenFromBehind) {
  const Eigen::Matrix3d R = rotationFromMounting({0, 0, 5});
  const Eigen::Vector3d right_V = R.row(0).transpose();  // camera x axis in VCS
  EXPECT_LT(right_V.z(), 0.0);                           // the right edge of the image goes down
}

TEST(Mounting, RoundTripsAnglesAndMeasuresAngleExactly) {
  for (const MountingAngles a : {MountingAngles{3, -7, 2}, MountingAngles{90, 25, -4},
                                 MountingAngles{180, 15, 1}, MountingAngles{-90, 30, 3}}) {
    const MountingAngles b = mountingFromRotation(rotationFromMounting(a));
    EXPECT_NEAR(b.yaw_deg, a.yaw_deg, 1e-9);
    EXPECT_NEAR(b.pitch_deg, a.pitch_deg, 1e-9);
    EXPECT_NEAR(b.roll_deg, a.roll_deg, 1e-9);
  }
  const Eigen::Matrix3d R0 = rotationFromMounting({1, 2, 3});
  const Eigen::Matrix3d R1 = rotationFromMounting({1, 2, 3 + 1e-6});
  EXPECT_NEAR(rotationAngleDeg(R0, R1), 1e-6, 1e-12);
}

}  // namespace
}  // namespace vcalib
