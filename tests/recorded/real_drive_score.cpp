// A `vcalib replay` result on a KITTI raw drive scored against that drive's truth: test side.
#include "recorded/real_drive_score.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include <Eigen/Cholesky>

#include "daemon/replay.h"
#include "daemon/replay_result.h"  // tests/daemon: resultRotation
#include "vcalib/estimator/mounting.h"

namespace vcalib::test {

RealDriveReference referenceOf(const KittiDriveTruth& truth, double fallback_height_m,
                               const EligibleLimits& limits) {
  RealDriveReference ref;
  ref.forward_C = meanMotionDirection(truth, limits.min_speed_m_s);
  ref.up_from_lidar = !truth.roads.empty();
  ref.up_C = ref.up_from_lidar ? meanRoadUp(truth) : Eigen::Vector3d(truth.R_ImuToC.col(2));
  ref.height_m = ref.up_from_lidar ? meanRoadHeight(truth) : fallback_height_m;
  ref.R_VtoC = vcsToCamera(ref.forward_C, ref.up_C);
  ref.eligible_pairs =
      eligiblePairs(truth, limits.min_speed_m_s, limits.max_yaw_rate_rad_s, limits.max_accel_m_s2);
  return ref;
}

std::string realDriveConfig(const RealDriveReference& ref, const std::string& method,
                            const std::string& extra, const std::string& estimator_extra,
                            const ReplayStart& start) {
  const double off = start.angle_off_deg;
  const MountingAngles a = mountingFromRotation(ref.R_VtoC);
  char mounting[160];
  std::snprintf(mounting, sizeof mounting,
                "mounting: {yaw_deg: %.4f, pitch_deg: %.4f, roll_deg: %.4f, height_m: %.4f}\n",
                a.yaw_deg + off, a.pitch_deg + off, a.roll_deg + off,
                ref.height_m * start.height_factor);
  // The README's minimal configuration: the drive brings its camera and motion, the road ROI is
  // derived; the method, and no LCM traffic from a test.
  return "camera: {name: kitti}\n" + std::string(mounting) + "estimator: {method: " + method +
         estimator_extra +
         "}\n"
         "output: {lcm_url: \"memq://\", publish_rate_hz: 4}\n" +
         extra + "\n";
}

ReplayScore scoreReplay(const nlohmann::json& r, const RealDriveReference& ref, double t0_s) {
  ReplayScore s;
  s.status = r["status"].get<std::string>();
  const Eigen::Matrix3d R = resultRotation(r);
  const Eigen::Vector3d t_c(r["t_c"][0].get<double>(), r["t_c"][1].get<double>(),
                            r["t_c"][2].get<double>());
  // t_c = R_e [-1, 0, 0] for forward motion: minus the direction the vehicle moves.
  s.motion_dir_err_deg = angleDeg(t_c, -ref.forward_C);
  if (ref.forward_lidar_C) s.motion_dir_lidar_err_deg = angleDeg(t_c, -*ref.forward_lidar_C);
  if (ref.up_from_lidar) s.road_normal_err_deg = angleDeg(R.col(2), ref.up_C);
  if (r["height_m"].is_number())
    s.height_err_pct = 100.0 * (r["height_m"].get<double>() / ref.height_m - 1.0);
  s.rotation_err_deg = rotationAngleDeg(ref.R_VtoC, R);
  const MountingAngles truth = mountingFromRotation(ref.R_VtoC);
  const Eigen::Vector3d truth_ypr(truth.yaw_deg, truth.pitch_deg, truth.roll_deg);
  const MountingAngles estimate = mountingFromRotation(R);
  s.mount_err_ypr_deg =
      Eigen::Vector3d(estimate.yaw_deg, estimate.pitch_deg, estimate.roll_deg) - truth_ypr;
  s.pairs_used = r["frame_pairs_used"].get<int64_t>();
  s.pairs_eligible = ref.eligible_pairs;
  s.time_offset_status = r["time_offset_status"].get<std::string>();
  if (r["time_offset_ms"].is_number()) {
    s.time_offset_ms = r["time_offset_ms"].get<double>();
    s.time_offset_std_ms = r["time_offset_std_ms"].get<double>();
  }
  for (const nlohmann::json& e : r["timeline"]) {
    if (e["status"].get<std::string>() == "calibrated") {
      s.first_calibrated_s = e["t"].get<double>() - t0_s;
      break;
    }
  }
  // Coverage of the published 95% interval by the truth, from the first "calibrated" on.
  Eigen::Vector3d inside = Eigen::Vector3d::Zero();
  double nees_sum = 0.0;
  bool calibrated = false;
  for (const nlohmann::json& e : r["timeline"]) {
    calibrated = calibrated || e["status"].get<std::string>() == "calibrated";
    if (!calibrated || !e.contains("std_deg") || !e["std_deg"].is_array() ||
        !e["covariance"].is_array())
      continue;
    Eigen::Vector3d err, sd;
    Eigen::Matrix3d C;
    for (int k = 0; k < 3; ++k) {
      err(k) = e["mount_ypr_deg"][k].get<double>() - truth_ypr(k);
      sd(k) = e["std_deg"][k].get<double>();
      for (int j = 0; j < 3; ++j) C(k, j) = e["covariance"][k][j].get<double>();
    }
    for (int k = 0; k < 3; ++k)
      if (std::abs(err(k)) <= 1.96 * sd(k)) inside(k) += 1.0;
    nees_sum += err.dot(C.ldlt().solve(err));
    ++s.covered_entries;
  }
  if (s.covered_entries > 0) {
    s.coverage = inside / static_cast<double>(s.covered_entries);
    s.nees = nees_sum / static_cast<double>(s.covered_entries);
  }
  return s;
}

bool replayDrive(const std::string& drive_dir, const std::string& config_yaml,
                 const std::string& scratch_dir, nlohmann::json* result, std::string* why) {
  ReplayOptions o;
  o.config = scratch_dir + "/config.yaml";
  o.kitti = drive_dir;
  o.output = scratch_dir + "/result.json";
  o.progress = false;
  if (!(std::ofstream(o.config) << config_yaml)) {
    *why = o.config + ": cannot write";
    return false;
  }
  if (const int rc = runReplay(o, why); rc != 0) {
    *why = "replay of " + drive_dir + " failed (" + std::to_string(rc) + "): " + *why;
    return false;
  }
  std::ifstream in(o.output);
  *result = nlohmann::json::parse(in, nullptr, false);
  if (result->is_discarded()) {
    *why = o.output + ": not JSON";
    return false;
  }
  return true;
}

}  // namespace vcalib::test
