// Derotates a frame pair with ground-truth poses: the second frame warped into the first camera's
// orientation, so that only the translation the estimator models remains (KITTI evaluation).
#pragma once

#include <Eigen/Core>

#include "vcalib/drivers/recorded/recorded_drive.h"
#include "vcalib/estimator/camera_model.h"
#include "vcalib/estimator/types.h"

namespace vcalib::recorded {

/// A frame pair made pure-translation with the true relative rotation.
struct DerotatedPair {
  Frame cur;          ///< frame b seen with camera a's orientation
  PairMotion motion;  ///< distance and speed from the poses
  Eigen::Vector3d motion_dir_C = Eigen::Vector3d::Zero();  ///< unit camera motion, camera a frame
  double turn_deg = 0.0;                                   ///< rotation removed, degrees
};

/// Warps frame b by K R_ab K^-1 (R_ab: camera b's axes in camera a's frame). The camera must have
/// no distortion (KITTI's rectified images); pose_a and pose_b are the poses of frames a and b.
DerotatedPair derotatePair(const CameraModel& camera, const PoseSample& pose_a,
                           const PoseSample& pose_b, const Frame& a, const Frame& b);

}  // namespace vcalib::recorded
