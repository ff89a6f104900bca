// Ground truth of a KITTI raw drive computed from its own files (calib, OXTS, lidar): test side.
#include "kitti_raw_truth.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace vcalib::test {
namespace {

namespace fs = std::filesystem;

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

// "KEY: v1 v2 ..." lines of a KITTI calib file -> key -> values.
bool readCalibFile(const std::string& path, std::map<std::string, std::vector<double>>* keys,
                   std::string* why) {
  std::ifstream in(path);
  if (!in) return fail(why, path + ": cannot open");
  std::string line;
  while (std::getline(in, line)) {
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::istringstream values(line.substr(colon + 1));
    std::vector<double>& v = (*keys)[line.substr(0, colon)];
    for (double x; values >> x;) v.push_back(x);
  }
  return true;
}

bool calibMatrix(const std::map<std::string, std::vector<double>>& keys, const std::string& path,
                 const std::string& key, Eigen::Matrix3d* R, std::string* why) {
  const auto it = keys.find(key);
  if (it == keys.end() || it->second.size() != 9)
    return fail(why, path + ": key " + key + " missing or not 9 numbers");
  for (int i = 0; i < 9; ++i) (*R)(i / 3, i % 3) = it->second[i];
  return true;
}

bool calibVector(const std::map<std::string, std::vector<double>>& keys, const std::string& path,
                 const std::string& key, Eigen::Vector3d* T, std::string* why) {
  const auto it = keys.find(key);
  if (it == keys.end() || it->second.size() != 3)
    return fail(why, path + ": key " + key + " missing or not 3 numbers");
  for (int i = 0; i < 3; ++i) (*T)(i) = it->second[i];
  return true;
}

// The calib files of the date folder -> IMU and velodyne to rectified camera 0.
bool loadCalib(const fs::path& date_dir, KittiDriveTruth* truth, std::string* why) {
  std::map<std::string, std::vector<double>> cam, velo, imu;
  const std::string cam_path = (date_dir / "calib_cam_to_cam.txt").string();
  const std::string velo_path = (date_dir / "calib_velo_to_cam.txt").string();
  const std::string imu_path = (date_dir / "calib_imu_to_velo.txt").string();
  Eigen::Matrix3d R_rect, R_vc, R_iv;
  Eigen::Vector3d T_vc;
  if (!readCalibFile(cam_path, &cam, why) || !readCalibFile(velo_path, &velo, why) ||
      !readCalibFile(imu_path, &imu, why) ||
      !calibMatrix(cam, cam_path, "R_rect_00", &R_rect, why) ||
      !calibMatrix(velo, velo_path, "R", &R_vc, why) ||
      !calibVector(velo, velo_path, "T", &T_vc, why) ||
      !calibMatrix(imu, imu_path, "R", &R_iv, why))
    return false;
  truth->R_VeloToC = R_rect * R_vc;
  truth->t_VeloToC = R_rect * T_vc;
  truth->R_ImuToC = R_rect * R_vc * R_iv;
  return true;
}

// "2011-09-26 13:10:51.175862102" (UTC) -> seconds since 1970.
bool parseKittiTime(const std::string& line, double* t_s) {
  std::tm tm{};
  double second;
  if (std::sscanf(line.c_str(), "%d-%d-%d %d:%d:%lf", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                  &tm.tm_hour, &tm.tm_min, &second) != 6)
    return false;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  *t_s = static_cast<double>(timegm(&tm)) + second;
  return true;
}

Eigen::Matrix3d rotX(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix();
}
Eigen::Matrix3d rotY(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix();
}

// OXTS field indices (oxts/dataformat.txt, 0-based).
constexpr int kRoll = 3, kPitch = 4, kYaw = 5, kVf = 8, kVl = 9, kVu = 10, kAf = 14, kWu = 22;
constexpr int kOxtsFields = 30;

bool loadOxts(const fs::path& drive, KittiDriveTruth* truth, std::string* why) {
  const std::string ts_path = (drive / "oxts" / "timestamps.txt").string();
  std::ifstream ts(ts_path);
  if (!ts) return fail(why, ts_path + ": cannot open");
  std::string line;
  for (int i = 0; std::getline(ts, line); ++i) {
    if (line.empty()) continue;
    double t_s;
    if (!parseKittiTime(line, &t_s))
      return fail(why, ts_path + ":" + std::to_string(i + 1) + ": not a KITTI date-time");
    if (truth->frames.empty()) truth->t0_s = t_s;
    char name[32];
    std::snprintf(name, sizeof name, "%010d.txt", i);
    const std::string path = (drive / "oxts" / "data" / name).string();
    std::ifstream in(path);
    if (!in) return fail(why, path + ": cannot open");
    std::vector<double> v;
    for (double x; in >> x;) v.push_back(x);
    if (v.size() != kOxtsFields)
      return fail(why, path + ": " + std::to_string(v.size()) + " numbers, expected 30");
    KittiFrameTruth f;
    f.t_s = t_s - truth->t0_s;
    const Eigen::Vector3d v_level(v[kVf], v[kVl], v[kVu]);
    const Eigen::Vector3d v_body =
        rotX(v[kRoll]).transpose() * rotY(v[kPitch]).transpose() * v_level;
    f.speed_m_s = v_body.norm();
    f.motion_dir_C = f.speed_m_s > 0 ? Eigen::Vector3d(truth->R_ImuToC * v_body / f.speed_m_s)
                                     : Eigen::Vector3d::Zero();
    f.yaw_rate_rad_s = v[kWu];
    f.accel_m_s2 = v[kAf];
    f.heading_rad = v[kYaw];
    f.pitch_rad = v[kPitch];
    truth->frames.push_back(f);
  }
  if (truth->frames.empty()) return fail(why, ts_path + ": no timestamps");
  return true;
}

bool loadLidar(const fs::path& drive, KittiDriveTruth* truth, std::string* why) {
  const fs::path dir = drive / "velodyne_points" / "data";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return true;  // no lidar: no road truth
  std::vector<fs::path> scans;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".bin") scans.push_back(e.path());
  std::sort(scans.begin(), scans.end());
  std::vector<Eigen::Vector3f> points;
  for (const fs::path& scan : scans) {
    KittiRoadTruth road;
    char* end = nullptr;
    const std::string stem = scan.stem().string();
    road.frame = std::strtoll(stem.c_str(), &end, 10);
    if (stem.empty() || *end != '\0')
      return fail(why, scan.string() + ": the file name is not a frame number");
    if (!readVelodyne(scan.string(), &points, why)) return false;
    correctVerticalAngle(&points);
    if (!fitRoadPlane(points, *truth, &road))
      return fail(why, scan.string() + ": no road plane among the points ahead of the car");
    truth->roads.push_back(road);
  }
  return true;
}

// Plane n.p + d = 0 (|n| = 1) through the points, least squares: n = smallest-variance axis.
void fitPlaneLeastSquares(const std::vector<Eigen::Vector3d>& pts, Eigen::Vector3d* n, double* d) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : pts) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  *n = eig.eigenvectors().col(0);
  if (n->z() < 0) *n = -*n;  // velodyne z is up
  *d = -n->dot(mean);
}

// Road region in the velodyne frame (x forward, y left, z up; the sensor is 1.73 m high).
constexpr double kMinAhead_m = 4.0, kMaxAhead_m = 25.0, kMaxLateral_m = 4.0;
constexpr double kRoadZ_m = -1.73, kMaxRoadZOffset_m = 0.3;
constexpr double kInlier_m = 0.05;  // lidar range noise ~2 cm, road roughness
constexpr int kRansacIterations = 400;
constexpr int kMinInliers = 500;
constexpr double kMaxTiltFromZ = 0.9848;  // cos 10 deg: candidate planes must be near level

}  // namespace

bool readVelodyne(const std::string& path, std::vector<Eigen::Vector3f>* points, std::string* why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(why, path + ": cannot open");
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() % (4 * sizeof(float)) != 0)
    return fail(why, path + ": size " + std::to_string(bytes.size()) +
                         " is not a multiple of 16 (x, y, z, reflectance as float32)");
  const size_t n = bytes.size() / (4 * sizeof(float));
  points->resize(n);
  for (size_t i = 0; i < n; ++i) {
    float xyzr[4];
    std::copy_n(bytes.data() + 16 * i, 16, reinterpret_cast<char*>(xyzr));
    (*points)[i] = Eigen::Vector3f(xyzr[0], xyzr[1], xyzr[2]);
  }
  return true;
}

void correctVerticalAngle(std::vector<Eigen::Vector3f>* points) {
  for (Eigen::Vector3f& p : *points) {
    const Eigen::Vector3d q = p.cast<double>();
    const Eigen::Vector3d axis = q.cross(Eigen::Vector3d::UnitZ());  // horizontal, across the ray
    if (axis.norm() < 1e-9) continue;
    p = (Eigen::AngleAxisd(kVerticalAngleOffsetRad, axis.normalized()) * q).cast<float>();
  }
}

bool fitRoadPlane(const std::vector<Eigen::Vector3f>& points_velo, const KittiDriveTruth& calib,
                  KittiRoadTruth* road) {
  std::vector<Eigen::Vector3d> pts;
  for (const Eigen::Vector3f& p : points_velo) {
    if (!p.allFinite()) continue;
    if (p.x() >= kMinAhead_m && p.x() <= kMaxAhead_m && std::abs(p.y()) < kMaxLateral_m &&
        std::abs(p.z() - kRoadZ_m) < kMaxRoadZOffset_m)
      pts.push_back(p.cast<double>());
  }
  road->candidates = static_cast<int>(pts.size());
  if (pts.size() < static_cast<size_t>(kMinInliers)) return false;
  std::mt19937 rng(12345);
  std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
  Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
  double best_d = -kRoadZ_m;
  int best_count = -1;
  for (int it = 0; it < kRansacIterations; ++it) {
    const Eigen::Vector3d &a = pts[pick(rng)], &b = pts[pick(rng)], &c = pts[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-6) continue;
    n.normalize();
    if (n.z() < 0) n = -n;
    if (n.z() < kMaxTiltFromZ) continue;
    const double d = -n.dot(a);
    int count = 0;
    for (const Eigen::Vector3d& p : pts) count += std::abs(n.dot(p) + d) < kInlier_m;
    if (count > best_count) best_count = count, best_n = n, best_d = d;
  }
  std::vector<Eigen::Vector3d> inliers;
  for (int refit = 0; refit < 3; ++refit) {
    inliers.clear();
    for (const Eigen::Vector3d& p : pts)
      if (std::abs(best_n.dot(p) + best_d) < kInlier_m) inliers.push_back(p);
    if (inliers.size() < static_cast<size_t>(kMinInliers)) return false;
    fitPlaneLeastSquares(inliers, &best_n, &best_d);
  }
  double sum2 = 0;
  int count = 0;
  for (const Eigen::Vector3d& p : pts) {
    const double e = best_n.dot(p) + best_d;
    if (std::abs(e) < kInlier_m) sum2 += e * e, ++count;
  }
  road->inliers = count;
  road->rms_m = std::sqrt(sum2 / std::max(count, 1));
  // p_C = R p_V + t: the plane n_C.p_C + d_C = 0 with n_C = R n_V, d_C = d - n_C.t; the camera
  // centre (origin) is at signed distance d_C above it.
  road->up_C = calib.R_VeloToC * best_n;
  road->height_m = best_d - road->up_C.dot(calib.t_VeloToC);
  return true;
}

bool loadKittiDriveTruth(const std::string& drive_dir, KittiDriveTruth* truth, std::string* why) {
  *truth = KittiDriveTruth{};
  const fs::path drive = fs::path(drive_dir).lexically_normal();
  const fs::path date_dir = (drive.has_filename() ? drive : drive.parent_path()).parent_path();
  return loadCalib(date_dir, truth, why) && loadOxts(drive, truth, why) &&
         loadLidar(drive, truth, why);
}

Eigen::Vector3d meanMotionDirection(const KittiDriveTruth& truth, double min_speed_m_s) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const KittiFrameTruth& f : truth.frames)
    if (f.speed_m_s >= min_speed_m_s) sum += f.motion_dir_C;
  return sum.norm() > 0 ? Eigen::Vector3d(sum.normalized()) : sum;
}

Eigen::Vector3d meanRoadUp(const KittiDriveTruth& truth) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const KittiRoadTruth& r : truth.roads) sum += r.up_C;
  return sum.norm() > 0 ? Eigen::Vector3d(sum.normalized()) : sum;
}

double meanRoadHeight(const KittiDriveTruth& truth) {
  if (truth.roads.empty()) return NAN;
  double sum = 0;
  for (const KittiRoadTruth& r : truth.roads) sum += r.height_m;
  return sum / static_cast<double>(truth.roads.size());
}

Eigen::Matrix3d vcsToCamera(const Eigen::Vector3d& forward_C, const Eigen::Vector3d& up_C) {
  const Eigen::Vector3d z = up_C.normalized();
  const Eigen::Vector3d x = (forward_C - forward_C.dot(z) * z).normalized();
  Eigen::Matrix3d R;  // columns: the VCS axes in camera coordinates
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

double yawRateLagMs(const KittiDriveTruth& truth) {
  const std::vector<KittiFrameTruth>& f = truth.frames;
  const size_t n = f.size();
  if (n < 20) return NAN;
  std::vector<double> integral(n, 0.0);  // of the rate from the first record, trapezoids
  for (size_t k = 1; k < n; ++k)
    integral[k] = integral[k - 1] +
                  0.5 * (f[k - 1].yaw_rate_rad_s + f[k].yaw_rate_rad_s) * (f[k].t_s - f[k - 1].t_s);
  auto integralAt = [&](double t) {
    const auto it = std::upper_bound(f.begin(), f.end(), t,
                                     [](double v, const KittiFrameTruth& r) { return v < r.t_s; });
    const size_t k = std::clamp<size_t>(static_cast<size_t>(it - f.begin()), 1, n - 1) - 1;
    const double tau = t - f[k].t_s, span = f[k + 1].t_s - f[k].t_s;
    const double w0 = f[k].yaw_rate_rad_s, w1 = f[k + 1].yaw_rate_rad_s;
    return integral[k] + w0 * tau + (w1 - w0) * tau * tau / (2.0 * span);
  };
  constexpr int kMaxLagMs = 200;
  std::vector<double> cost;
  for (int lag_ms = -kMaxLagMs; lag_ms <= kMaxLagMs; ++lag_ms) {
    const double lag = 1e-3 * lag_ms;
    double sum = 0.0;
    int count = 0;
    for (size_t k = 0; k + 1 < n; ++k) {
      const double a = f[k].t_s + lag, b = f[k + 1].t_s + lag;
      if (a < f.front().t_s || b > f.back().t_s || !(b > a)) continue;
      double dh = f[k + 1].heading_rad - f[k].heading_rad;
      dh = std::remainder(dh, 2.0 * M_PI);
      const double e = dh / (f[k + 1].t_s - f[k].t_s) - (integralAt(b) - integralAt(a)) / (b - a);
      sum += e * e;
      ++count;
    }
    cost.push_back(count > 0 ? sum / count : INFINITY);
  }
  const size_t j = static_cast<size_t>(std::min_element(cost.begin(), cost.end()) - cost.begin());
  double lag_ms = static_cast<double>(j) - kMaxLagMs;
  if (j > 0 && j + 1 < cost.size()) {
    const double denom = cost[j - 1] - 2.0 * cost[j] + cost[j + 1];
    if (denom > 0) lag_ms += 0.5 * (cost[j - 1] - cost[j + 1]) / denom;
  }
  return lag_ms;
}

int64_t eligiblePairs(const KittiDriveTruth& truth, double min_speed_m_s, double max_yaw_rate_rad_s,
                      double max_accel_m_s2) {
  int64_t n = 0;
  for (size_t k = 0; k + 1 < truth.frames.size(); ++k) {
    const KittiFrameTruth &a = truth.frames[k], &b = truth.frames[k + 1];
    n += 0.5 * (a.speed_m_s + b.speed_m_s) >= min_speed_m_s &&
         std::abs(0.5 * (a.yaw_rate_rad_s + b.yaw_rate_rad_s)) <= max_yaw_rate_rad_s &&
         std::abs(0.5 * (a.accel_m_s2 + b.accel_m_s2)) <= max_accel_m_s2;
  }
  return n;
}

}  // namespace vcalib::test
