// Per-pair accuracy of the estimator on real KITTI frames against the KITTI poses: each pair is
// derotated with the true relative rotation, then t_c and the height are compared with the truth.
//
// The measurer assumes straight driving (Miksch et al. 2010 Sec. III-A), and the KITTI sequence in
// ../shared/data turns by ~98 deg, so the second frame of each pair is warped by K R_rel K^-1
// (the true rotation between the two camera poses) into the orientation of the first. What
// remains is the pure translation the method models, on real images: real texture, real road,
// real exposure. Truth: the motion direction from poses.txt, and KITTI's documented camera
// height of 1.65 m (Geiger et al., "Vision meets robotics: the KITTI dataset", 2013, Fig. 3).
//
// Usage: kitti_accuracy [KITTI_ODOMETRY_DIR]   (default ../shared/data/kitti_odometry_turn)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "vcalib/drivers/recorded/pose_derotation.h"
#include "vcalib/drivers/recorded/recorded_drive.h"
#include "vcalib/estimator/calibrator.h"
#include "vcalib/estimator/mounting.h"
#include "vcalib/estimator/pair_measurer.h"

namespace {

constexpr double kKittiCameraHeight_m = 1.65;
constexpr double kRadToDeg = 180.0 / M_PI;

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  const std::string dir = argc > 1 ? argv[1] : "../shared/data/kitti_odometry_turn";
  vcalib::recorded::RecordedDrive drive;
  std::string why;
  if (!vcalib::recorded::openRecordedDrive(dir, {}, &drive, &why)) {
    std::fprintf(stderr, "kitti_accuracy: %s\n", why.c_str());
    return 1;
  }
  if (!drive.camera || drive.poses.empty()) {
    std::fprintf(stderr, "kitti_accuracy: %s has no calib.txt intrinsics or no poses.txt\n",
                 dir.c_str());
    return 1;
  }
  const vcalib::CameraModel& cam = *drive.camera;
  std::vector<vcalib::Frame> frames;
  if (const int rc = drive.frames->open(); rc != 0) {
    std::fprintf(stderr, "kitti_accuracy: cannot open the frames of %s (%d)\n", dir.c_str(), rc);
    return 1;
  }
  for (vcalib::Frame f; drive.frames->read(&f, 0) == 0;) frames.push_back(f);
  const size_t n = std::min(frames.size(), drive.poses.size());
  if (n < 2) {
    std::fprintf(stderr, "kitti_accuracy: fewer than 2 frames with poses in %s\n", dir.c_str());
    return 1;
  }

  // The road is visible from ~6 m on (1.65 m high, 376 rows, fy 718): a longer ROI than the
  // default 1-8 m of a wide-angle car camera.
  vcalib::MeasurerOptions options = vcalib::CalibratorOptions{}.measurer;
  options.rectify.roi_min_range_m = 5.0;
  options.rectify.roi_max_range_m = 20.0;
  const Eigen::Matrix3d R_nominal = vcalib::rotationFromMounting({});  // level forward camera
  vcalib::PairMeasurer measurer(cam, options);

  std::printf("KITTI odometry %s: %zu frames, %dx%d, fx %.3f\n", dir.c_str(), n, cam.width,
              cam.height, cam.fx);
  std::printf("%4s %8s %7s %10s %9s %9s %9s %6s  %s\n", "pair", "turn_deg", "dist_m", "tc_err_deg",
              "height_m", "pitch_deg", "roll_deg", "road", "result");
  std::vector<double> tc_err, height, pitch, roll;
  int ok = 0;
  for (size_t i = 0; i + 1 < n; ++i) {
    const vcalib::recorded::DerotatedPair pair = vcalib::recorded::derotatePair(
        cam, drive.poses[i], drive.poses[i + 1], frames[i], frames[i + 1]);
    const vcalib::PairMotion& motion = pair.motion;
    const double turn_deg = pair.turn_deg;
    const vcalib::PairMeasurement m =
        measurer.measure(frames[i], pair.cur, motion, R_nominal, kKittiCameraHeight_m);
    if (!m.ok) {
      std::printf("%4zu %8.2f %7.3f %10s %9s %9s %9s %6d  %s\n", i, turn_deg, motion.distance_m,
                  "-", "-", "-", "-", m.road_inliers, m.rejection.c_str());
      continue;
    }
    // t_c is the motion of the scene relative to the camera: minus the camera's motion.
    const double err =
        std::acos(std::clamp((-m.t_c).dot(pair.motion_dir_C), -1.0, 1.0)) * kRadToDeg;
    const vcalib::MountingAngles ang = vcalib::mountingFromRotation(m.R_VtoC);
    tc_err.push_back(err);
    pitch.push_back(ang.pitch_deg);
    roll.push_back(ang.roll_deg);
    if (m.height_m) height.push_back(*m.height_m);
    ++ok;
    std::printf("%4zu %8.2f %7.3f %10.3f %9.3f %9.3f %9.3f %6d  ok\n", i, turn_deg,
                motion.distance_m, err, m.height_m ? *m.height_m : NAN, ang.pitch_deg, ang.roll_deg,
                m.road_inliers);
  }
  std::printf("\npairs measured: %d of %zu\n", ok, n - 1);
  std::printf("t_c angle error vs poses: median %.3f deg, p90 %.3f deg\n", median(tc_err),
              percentile(tc_err, 0.9));
  const double h = median(height);
  std::printf("height: median %.3f m (KITTI: %.2f m, %+.1f%%), p10..p90 %.3f..%.3f m\n", h,
              kKittiCameraHeight_m, 100.0 * (h / kKittiCameraHeight_m - 1.0),
              percentile(height, 0.1), percentile(height, 0.9));
  std::printf(
      "road-normal angles of R_e: pitch median %.3f deg (p10..p90 %.3f..%.3f), roll median "
      "%.3f deg (p10..p90 %.3f..%.3f)\n",
      median(pitch), percentile(pitch, 0.1), percentile(pitch, 0.9), median(roll),
      percentile(roll, 0.1), percentile(roll, 0.9));
  return ok > 0 ? 0 : 1;
}
