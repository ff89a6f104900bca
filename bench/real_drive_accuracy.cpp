// Accuracy of `vcalib replay` on the real KITTI raw drives against truth from their own files.
//
// For each drive, gating variant and method (vcalib, opencv-baseline) the replay runs with the
// README's minimal configuration: nominal mounting 2 deg off the truth in yaw, pitch and roll and
// the height 10% high (tests/recorded/real_drive_score.h). Truth
// (tests/recorded/kitti_raw_truth.h): the mean OXTS motion direction over frames >= 5 m/s, the mean
// lidar road normal and height (drive 0013; drive 0001 has no lidar: its up axis is the IMU's, its
// height 0013's, same car and day); with lidar also the mean motion direction of the lidar
// odometry (tests/recorded/lidar_odometry.h), a truth without the IMU. Eligible pairs: OXTS speed
// >= 5 m/s, |yaw rate| <= 3 deg/s, |acceleration| <= 1 m/s^2.
//
// Usage: real_drive_accuracy [KITTI_RAW_DATE_DIR]   (default ../shared/data/kitti_raw/2011_09_26)
#include <unistd.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <opencv2/core/utility.hpp>

#include "recorded/kitti_raw_truth.h"
#include "recorded/lidar_odometry.h"
#include "recorded/real_drive_score.h"
#include "vcalib/estimator/mounting.h"

namespace {

using vcalib::test::KittiDriveTruth;
using vcalib::test::RealDriveReference;
using vcalib::test::ReplayScore;

std::string number(const std::optional<double>& v, const char* format) {
  if (!v) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, *v);
  return buf;
}

void printTruth(const char* drive, const KittiDriveTruth& truth, const RealDriveReference& ref) {
  const vcalib::MountingAngles a = vcalib::mountingFromRotation(ref.R_VtoC);
  const std::optional<Eigen::Vector3d>& lidar = ref.forward_lidar_C;
  double sum2 = 0;
  int n = 0;
  for (const vcalib::test::KittiFrameTruth& f : truth.frames)
    if (f.speed_m_s >= 5.0)
      sum2 += std::pow(vcalib::test::angleDeg(f.motion_dir_C, ref.forward_C), 2), ++n;
  std::printf(
      "%s: %zu frames, %zu lidar scans; truth mounting yaw %.3f pitch %.3f roll %.3f deg (up from "
      "%s), height %.4f m; motion direction scatter %.3f deg RMS over %d frames; eligible pairs "
      "%lld; lidar odometry's motion direction %s deg from OXTS's, %s deg above the road plane; "
      "OXTS yaw rate %.1f ms late against its heading\n",
      drive, truth.frames.size(), truth.roads.size(), a.yaw_deg, a.pitch_deg, a.roll_deg,
      ref.up_from_lidar ? "lidar" : "the IMU", ref.height_m, std::sqrt(sum2 / std::max(n, 1)), n,
      static_cast<long long>(ref.eligible_pairs),
      lidar ? number(vcalib::test::angleDeg(*lidar, ref.forward_C), "%.3f").c_str() : "n/a",
      lidar ? number(std::asin(lidar->dot(ref.up_C)) * 180.0 / M_PI, "%+.3f").c_str() : "n/a",
      vcalib::test::yawRateLagMs(truth));
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  const std::string date_dir = argc > 1 ? argv[1] : "../shared/data/kitti_raw/2011_09_26";
  const char* drives[] = {"2011_09_26_drive_0013_sync", "2011_09_26_drive_0001_sync"};
  const struct {
    const char* name;
    const char* yaml;       // appended to the configuration
    const char* estimator;  // appended to its estimator keys
  } gatings[] = {
      {"defaults (3 deg/s, 1 m/s^2)", "", ""},
      {"straight (0.573 deg/s, 0.5 m/s^2)",
       "gating: {max_yaw_rate_deg_s: 0.573, max_accel_m_s2: 0.5}", ""},
      {"defaults, pure-translation pairs", "", ", pair_rotation: false"},
      {"defaults, pair rotation refined by the images", "", ", pair_rotation_source: images"}};
  const char* methods[] = {"vcalib", "opencv-baseline"};
  const std::string scratch =
      (std::filesystem::temp_directory_path() / ("real_drive_accuracy." + std::to_string(getpid())))
          .string();
  std::filesystem::create_directories(scratch);

  std::string rows, rejections, start_rows;
  double fallback_height_m = NAN;  // drive 0013's lidar height, for 0001 (no lidar)
  for (const char* drive : drives) {
    const std::string dir = date_dir + "/" + drive;
    KittiDriveTruth truth;
    std::string why;
    if (!vcalib::test::loadKittiDriveTruth(dir, &truth, &why)) {
      std::fprintf(stderr, "real_drive_accuracy: %s\n", why.c_str());
      return 1;
    }
    if (!truth.roads.empty()) fallback_height_m = vcalib::test::meanRoadHeight(truth);
    RealDriveReference ref = vcalib::test::referenceOf(truth, fallback_height_m);
    if (!truth.roads.empty()) {
      std::vector<vcalib::test::LidarChord> chords;
      if (!vcalib::test::lidarChords(dir, truth, +1, &chords, &why)) {
        std::fprintf(stderr, "real_drive_accuracy: %s\n", why.c_str());
        return 1;
      }
      ref.forward_lidar_C = vcalib::test::meanChordDirection(chords);
    }
    printTruth(drive, truth, ref);
    for (const auto& gating : gatings) {
      for (const char* method : methods) {
        nlohmann::json result;
        const auto t0 = std::chrono::steady_clock::now();
        if (!vcalib::test::replayDrive(
                dir, vcalib::test::realDriveConfig(ref, method, gating.yaml, gating.estimator),
                scratch, &result, &why)) {
          std::fprintf(stderr, "real_drive_accuracy: %s\n", why.c_str());
          return 1;
        }
        const double wall_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const ReplayScore s = vcalib::test::scoreReplay(result, ref, truth.t0_s);
        char row[512];
        std::snprintf(row, sizeof row,
                      "| %s | %s | %s | %s | %.3f | %s | %s | %s | %.3f | %+.3f / %+.3f / %+.3f "
                      "| %lld / %lld | %s | %s %s (std %s) | %.0f |\n",
                      drive + 11, gating.name, method, s.status.c_str(), s.motion_dir_err_deg,
                      number(s.motion_dir_lidar_err_deg, "%.3f").c_str(),
                      number(s.road_normal_err_deg, "%.3f").c_str(),
                      number(s.height_err_pct, "%+.2f").c_str(), s.rotation_err_deg,
                      s.mount_err_ypr_deg(0), s.mount_err_ypr_deg(1), s.mount_err_ypr_deg(2),
                      static_cast<long long>(s.pairs_used),
                      static_cast<long long>(s.pairs_eligible),
                      s.first_calibrated_s ? number(s.first_calibrated_s, "%.1f").c_str() : "never",
                      s.time_offset_status.c_str(), number(s.time_offset_ms, "%.1f").c_str(),
                      number(s.time_offset_std_ms, "%.1f").c_str(), wall_s);
        rows += row;
        rejections += std::string("- ") + (drive + 11) + ", " + gating.name + ", " + method +
                      ": gate " + result["gate_rejections"].dump() + ", estimator " +
                      result["estimator_rejections"].dump() + "\n";
        std::fprintf(stderr, "%s", row);
      }
    }
    // vcalib from each of the five starts, with the default pair rotation source and the images'.
    for (const vcalib::test::ReplayStart& start : vcalib::test::kReplayStarts) {
      std::string cells;
      for (const char* source : {"", ", pair_rotation_source: images"}) {
        nlohmann::json result;
        if (!vcalib::test::replayDrive(
                dir, vcalib::test::realDriveConfig(ref, "vcalib", "", source, start), scratch,
                &result, &why)) {
          std::fprintf(stderr, "real_drive_accuracy: %s\n", why.c_str());
          return 1;
        }
        const ReplayScore s = vcalib::test::scoreReplay(result, ref, truth.t0_s);
        cells += " | " + number(s.motion_dir_err_deg, "%.3f") + " / " +
                 number(s.road_normal_err_deg, "%.3f") + " / " +
                 number(s.height_err_pct, "%+.2f%%") + " / " +
                 (s.first_calibrated_s ? number(s.first_calibrated_s, "%.1f s") : "never");
      }
      char row[512];
      std::snprintf(row, sizeof row, "| %s | %+.0f deg, x%.2f%s |\n", drive + 11,
                    start.angle_off_deg, start.height_factor, cells.c_str());
      start_rows += row;
      std::fprintf(stderr, "%s", row);
    }
  }
  std::filesystem::remove_all(scratch);
  std::printf(
      "\n| drive | gating | method | status | motion dir err (deg) | vs lidar odometry (deg) "
      "| road normal err (deg) | height err (%%) | R_e err (deg) | yaw / pitch / roll err (deg) "
      "| pairs used / eligible | first calibrated (s) | time offset (ms) | wall (s) "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n%s\nRejections:\n%s",
      rows.c_str(), rejections.c_str());
  std::printf(
      "\nFrom five starts (defaults), motion dir / road normal / height err / first calibrated:\n\n"
      "| drive | start (each angle, height) | vcalib (pair rotation: vehicle, the default) "
      "| pair rotation refined by the images |\n|---|---|---|---|\n%s",
      start_rows.c_str());
  return 0;
}
