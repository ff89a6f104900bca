// Frame-pair derotation with ground-truth poses (homography K R K^-1, OpenCV warp).
#include "vcalib/drivers/recorded/pose_derotation.h"

#include <Eigen/Geometry>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

namespace vcalib::recorded {

DerotatedPair derotatePair(const CameraModel& camera, const PoseSample& pose_a,
                           const PoseSample& pose_b, const Frame& a, const Frame& b) {
  DerotatedPair out;
  const Eigen::Matrix3d R_ab = pose_a.R_CtoW.transpose() * pose_b.R_CtoW;
  const Eigen::Vector3d t_a = pose_a.R_CtoW.transpose() * (pose_b.p_W - pose_a.p_W);
  Eigen::Matrix3d K;
  cv::cv2eigen(cv::Mat(camera.K()), K);
  // A ray r_b of camera b is R_ab r_b in camera a's axes: x_a = K R_ab K^-1 x_b.
  cv::Mat H;
  cv::eigen2cv(Eigen::Matrix3d(K * R_ab * K.inverse()), H);
  out.cur.t_ns = b.t_ns;
  out.cur.sequence = b.sequence;
  cv::warpPerspective(b.gray, out.cur.gray, H, b.gray.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      cv::Scalar(0));
  out.motion.speed_known = true;
  out.motion.yaw_rate_known = true;  // derotated by the poses: no rotation left over the pair
  out.motion.distance_m = t_a.norm();
  const double dt_s = static_cast<double>(b.t_ns - a.t_ns) * 1e-9;
  out.motion.speed_m_s = dt_s > 0 ? out.motion.distance_m / dt_s : 0.0;
  if (out.motion.distance_m > 0) out.motion_dir_C = t_a / out.motion.distance_m;
  out.turn_deg = Eigen::AngleAxisd(R_ab).angle() * 180.0 / M_PI;
  return out;
}

}  // namespace vcalib::recorded
