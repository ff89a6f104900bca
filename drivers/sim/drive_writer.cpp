// writeDrive: PNG frames, timestamps, intrinsics, candump log, DBC, motion and truth CSVs.
#include "drivers/sim/drive_writer.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>

#include "drivers/sim/sim_can.h"
#include "vcalib/drivers/can/candump_log.h"

namespace vcalib::sim {
namespace {

// Seconds on the files' clock, exact to the ns: "1700000000.033333333".
std::string fileTime(int64_t t_ns) {
  const int64_t ns = kDriveEpochS * 1000000000 + t_ns;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%" PRId64 ".%09" PRId64, ns / 1000000000, ns % 1000000000);
  return buf;
}

bool fail(std::string* why, const std::string& msg) {
  if (why) *why = msg;
  return false;
}

bool writeText(const std::filesystem::path& path, const std::string& text, std::string* why) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) return fail(why, path.string() + ": cannot write");
  return true;
}

bool writeIntrinsics(const std::filesystem::path& path, const CameraModel& cam, std::string* why) {
  try {
    cv::FileStorage fs(path.string(), cv::FileStorage::WRITE);
    if (!fs.isOpened()) return fail(why, path.string() + ": cannot write");
    fs << "image_width" << cam.width << "image_height" << cam.height;
    fs << "camera_matrix" << cv::Mat(cam.K());
    const cv::Vec<double, 5> d = cam.distCoeffs();
    fs << "distortion_coefficients" << cv::Mat(1, 5, CV_64F, const_cast<double*>(d.val)).clone();
    fs.release();
  } catch (const cv::Exception& e) {
    return fail(why, path.string() + ": " + e.what());
  }
  return true;
}

}  // namespace

bool writeDrive(const DriveSimulator& sim, const std::string& dir, std::string* why) {
  namespace fs = std::filesystem;
  if (!sim.valid()) return fail(why, "writeDrive: the scenario is invalid");
  const fs::path root(dir), frames_dir = root / "frames";
  std::error_code ec;
  fs::create_directories(frames_dir, ec);
  if (ec) return fail(why, frames_dir.string() + ": " + ec.message());

  std::string timestamps,
      truth_csv =
          "t,yaw_deg,pitch_deg,roll_deg,height_m,speed_m_s,yaw_rate_rad_s,body_pitch_deg,"
          "body_roll_deg,road_pitch_deg,velocity_yaw_deg,lever_arm_x_m,can_time_offset_s\n";
  for (int64_t i = 0; i < sim.frameCount(); ++i) {
    const Frame f = sim.render(i);
    char name[32];
    std::snprintf(name, sizeof name, "%06" PRId64 ".png", i);
    const fs::path png = frames_dir / name;
    try {
      if (!cv::imwrite(png.string(), f.gray)) return fail(why, png.string() + ": cannot write");
    } catch (const cv::Exception& e) {
      return fail(why, png.string() + ": " + e.what());
    }
    timestamps += fileTime(f.t_ns) + "\n";
    const FrameTruth t = sim.truth(i);
    // The camera's velocity direction in the road frame below the vehicle (lever arm in curves).
    const Eigen::Vector3d v_road = t.R_RoadToC.transpose() * t.velocity_C_m_s;
    constexpr double kDeg = 180.0 / 3.14159265358979323846;
    char row[384];
    std::snprintf(row, sizeof row,
                  "%s,%.9f,%.9f,%.9f,%.6f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.6f,%.6f\n",
                  fileTime(t.t_ns).c_str(), t.mount.yaw_deg, t.mount.pitch_deg, t.mount.roll_deg,
                  t.height_m, t.speed_m_s, t.yaw_rate_rad_s, t.body_pitch_rad * kDeg,
                  t.body_roll_rad * kDeg, t.road_pitch_rad * kDeg,
                  std::atan2(v_road.y(), v_road.x()) * kDeg, t.lever_arm_x_m, t.can_time_offset_s);
    truth_csv += row;
  }
  if (!writeText(frames_dir / "timestamps.txt", timestamps, why)) return false;
  if (!writeText(root / "truth.csv", truth_csv, why)) return false;
  if (!writeIntrinsics(root / "intrinsics.yaml", sim.scenario().camera, why)) return false;

  const int64_t end_ns = static_cast<int64_t>(sim.durationS() * 1e9) + 1;
  const std::vector<VehicleSample> samples = sim.vehicleSamples(0, end_ns);
  std::string motion = "t,speed_m_s,yaw_rate_rad_s\n";
  for (const VehicleSample& s : samples) {
    char row[128];
    std::snprintf(row, sizeof row, "%s,%.6f,%.9f\n", fileTime(s.t_ns).c_str(), s.speed_m_s,
                  s.yaw_rate_rad_s);
    motion += row;
  }
  if (!writeText(root / "motion.csv", motion, why)) return false;

  std::string can_log;
  for (CanFrame frame : encodeVehicleSamples(samples)) {
    frame.t_ns += kDriveEpochS * 1000000000;
    can_log += formatCandumpLine(frame, "vcan0") + "\n";
  }
  if (!writeText(root / "can.log", can_log, why)) return false;
  return writeText(root / "vehicle.dbc", simVehicleDbcText(), why);
}

}  // namespace vcalib::sim
