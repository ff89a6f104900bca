// Camera intrinsics files: OpenCV FileStorage YAML and ROS camera_info YAML (read), OpenCV (write).
#pragma once

#include <string>
#include <vector>

#include "vcalib/estimator/camera_model.h"

namespace vcalib::recorded {

/// Loads intrinsics from `path`, detecting the format: OpenCV FileStorage YAML ("%YAML:1.0"
/// header, camera_matrix and distortion_coefficients as !!opencv-matrix, image_width,
/// image_height) or ROS camera_info YAML (image_width, image_height, camera_matrix {rows, cols,
/// data}, distortion_model plumb_bob or rational_polynomial, distortion_coefficients {data}).
/// Up to 5 distortion coefficients (k1 k2 p1 p2 k3) are used; more are accepted only when zero.
/// Skew must be zero. The result is checked with CameraModel::isValid. On failure *camera is
/// unchanged and *why names the file, the key (and the line when known) and the problem.
bool loadIntrinsics(const std::string& path, CameraModel* camera, std::string* why);

/// Parses intrinsics from text as loadIntrinsics does; `name` stands for the file in errors.
bool parseIntrinsics(const std::string& text, const std::string& name, CameraModel* camera,
                     std::string* why);

/// Writes `camera` as OpenCV FileStorage YAML (the format loadIntrinsics reads back exactly).
/// False with the reason in *why when the model is invalid or the file cannot be written.
bool saveIntrinsicsOpenCv(const std::string& path, const CameraModel& camera, std::string* why);

/// A camera model from a row-major 3x3 camera matrix K (fx = K[0], cx = K[2], fy = K[4],
/// cy = K[5]) and OpenCV distortion coefficients D (k1 k2 p1 p2 [k3]; a missing k3 is 0).
/// K needs 9 values and D 4 or more; the caller checks them and the result (isValid).
CameraModel cameraFromMatrices(int width, int height, const std::vector<double>& K,
                               const std::vector<double>& D);

/// Checks that an image of width x height matches the intrinsics' image size; false with a
/// message naming `where` and both sizes.
bool checkImageSize(const CameraModel& camera, int width, int height, const std::string& where,
                    std::string* why);

}  // namespace vcalib::recorded
