// Pinhole camera with OpenCV radial/tangential distortion: pixel <-> normalised coordinates.
#pragma once

#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace vcalib {

/// Intrinsics as a plain struct; loading them from files is a driver concern.
struct CameraModel {
  int width = 0;                                  ///< image width, px
  int height = 0;                                 ///< image height, px
  double fx = 0, fy = 0, cx = 0, cy = 0;          ///< pinhole parameters, px
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;  ///< OpenCV distortion coefficients

  bool isValid(std::string* why) const;
  bool hasDistortion() const { return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 || k3 != 0; }
  cv::Matx33d K() const { return {fx, 0, cx, 0, fy, cy, 0, 0, 1}; }
  /// Distortion coefficients in OpenCV order (k1, k2, p1, p2, k3).
  cv::Vec<double, 5> distCoeffs() const { return {k1, k2, p1, p2, k3}; }

  /// Pixel -> undistorted normalised image coordinates (x/z, y/z).
  Eigen::Vector2d normalize(const Eigen::Vector2d& pixel) const;
  /// Undistorted normalised coordinates -> pixel (applies distortion).
  Eigen::Vector2d project(const Eigen::Vector2d& normalized) const;
  /// Camera-frame 3-D point -> pixel; false if the point is not in front of the camera.
  bool projectPoint(const Eigen::Vector3d& p_C, Eigen::Vector2d* pixel) const;
};

}  // namespace vcalib
