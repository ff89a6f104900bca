// Camera motion between two lidar scans of a KITTI raw drive by point-to-plane ICP: test side.
#include "recorded/lidar_odometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace vcalib::test {
namespace {

// Points used: beyond the car's own body and the near-field blur, within the dense range.
constexpr double kMinRange_m = 4.0, kMaxRange_m = 50.0;
constexpr double kTargetVoxel_m = 0.2, kSourceVoxel_m = 0.5;
constexpr double kNormalRadius_m = 0.6;
constexpr double kHuber_m = 0.1;
constexpr int kIterations = 60;
constexpr int kMinInliers = 2000;
constexpr double kScanPeriod_s = 0.1035;  // timestamps_end - timestamps_start of the drives

int64_t cellKey(const Eigen::Vector3d& p, double cell) {
  const int64_t x = static_cast<int64_t>(std::floor(p.x() / cell)) + (1 << 20);
  const int64_t y = static_cast<int64_t>(std::floor(p.y() / cell)) + (1 << 20);
  const int64_t z = static_cast<int64_t>(std::floor(p.z() / cell)) + (1 << 20);
  return (x << 42) | (y << 21) | z;
}

// Centroids of the points per voxel.
std::vector<Eigen::Vector3d> voxelDownsample(const std::vector<Eigen::Vector3d>& pts,
                                             double voxel) {
  std::unordered_map<int64_t, std::pair<Eigen::Vector3d, int>> sums;
  for (const Eigen::Vector3d& p : pts) {
    auto& s = sums.try_emplace(cellKey(p, voxel), Eigen::Vector3d::Zero(), 0).first->second;
    s.first += p;
    ++s.second;
  }
  std::vector<Eigen::Vector3d> out;
  out.reserve(sums.size());
  for (const auto& [key, s] : sums) out.push_back(s.first / s.second);
  std::sort(out.begin(), out.end(), [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });  // a fixed order: the same result on every run
  return out;
}

// Points hashed by cell, for radius queries over the 27 cells around a point.
class Grid {
 public:
  Grid(const std::vector<Eigen::Vector3d>& pts, double cell) : pts_(pts), cell_(cell) {
    for (size_t i = 0; i < pts.size(); ++i) cells_[cellKey(pts[i], cell)].push_back(i);
  }
  template <typename F>
  void forNear(const Eigen::Vector3d& q, F&& f) const {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(cellKey(q + cell_ * Eigen::Vector3d(dx, dy, dz), cell_));
          if (it == cells_.end()) continue;
          for (size_t i : it->second) f(i);
        }
  }

 private:
  const std::vector<Eigen::Vector3d>& pts_;
  double cell_;
  std::unordered_map<int64_t, std::vector<size_t>> cells_;
};

// The OXTS velocity of `frame` in the velodyne frame, m/s.
Eigen::Vector3d velocityVelo(const KittiDriveTruth& truth, int64_t frame) {
  const KittiFrameTruth& f = truth.frames[static_cast<size_t>(frame)];
  return truth.R_VeloToC.transpose() * (f.speed_m_s * f.motion_dir_C);
}

// The scan's points in range, de-skewed to the instant the laser faces forward: a point at
// azimuth phi was measured at t + skew_sign * (-phi / 2 pi) * period, from where the sensor was
// then.
std::vector<Eigen::Vector3d> prepare(const std::vector<Eigen::Vector3f>& scan,
                                     const KittiDriveTruth& truth, int64_t frame, int skew_sign) {
  const Eigen::Vector3d v = velocityVelo(truth, frame);
  const double w = truth.frames[static_cast<size_t>(frame)].yaw_rate_rad_s;
  std::vector<Eigen::Vector3d> out;
  out.reserve(scan.size());
  for (const Eigen::Vector3f& pf : scan) {
    if (!pf.allFinite()) continue;
    const Eigen::Vector3d p = pf.cast<double>();
    const double range = p.norm();
    if (range < kMinRange_m || range > kMaxRange_m) continue;
    const double tau = skew_sign * (-std::atan2(p.y(), p.x()) / (2 * M_PI)) * kScanPeriod_s;
    out.push_back(Eigen::AngleAxisd(w * tau, Eigen::Vector3d::UnitZ()) * p + v * tau);
  }
  return out;
}

// The OXTS motion from `a` to `b` in the velodyne frame of `a` (p_a = R p_b + t).
void oxtsGuess(const KittiDriveTruth& truth, int64_t a, int64_t b, Eigen::Matrix3d* R,
               Eigen::Vector3d* t) {
  double heading = 0;
  *t = Eigen::Vector3d::Zero();
  for (int64_t k = a; k < b; ++k) {
    const double dt = truth.frames[k + 1].t_s - truth.frames[k].t_s;
    *t += Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) * velocityVelo(truth, k) * dt;
    heading += truth.frames[k].yaw_rate_rad_s * dt;
  }
  *R = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).matrix();
}

Eigen::Matrix3d expSO3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  return a < 1e-12 ? Eigen::Matrix3d::Identity()
                   : Eigen::Matrix3d(Eigen::AngleAxisd(a, w / a).matrix());
}

}  // namespace

bool registerScans(const std::vector<Eigen::Vector3f>& from, const std::vector<Eigen::Vector3f>& to,
                   int64_t from_frame, int64_t to_frame, const KittiDriveTruth& truth,
                   int skew_sign, LidarChord* chord) {
  const int64_t n = static_cast<int64_t>(truth.frames.size());
  if (from_frame < 0 || to_frame >= n || from_frame >= to_frame) return false;
  const std::vector<Eigen::Vector3d> target =
      voxelDownsample(prepare(from, truth, from_frame, skew_sign), kTargetVoxel_m);
  const std::vector<Eigen::Vector3d> source =
      voxelDownsample(prepare(to, truth, to_frame, skew_sign), kSourceVoxel_m);
  const Grid grid(target, kNormalRadius_m);

  // Target normals by local PCA; points on no plane get none.
  std::vector<Eigen::Vector3d> normal(target.size(), Eigen::Vector3d::Zero());
  for (size_t i = 0; i < target.size(); ++i) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    int count = 0;
    grid.forNear(target[i], [&](size_t j) {
      const Eigen::Vector3d d = target[j] - target[i];
      if (d.squaredNorm() > kNormalRadius_m * kNormalRadius_m) return;
      mean += target[j];
      second += target[j] * target[j].transpose();
      ++count;
    });
    if (count < 6) continue;
    mean /= count;
    const Eigen::Matrix3d cov = second / count - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    if (eig.eigenvalues()(0) > 0.05 * eig.eigenvalues()(1)) continue;  // not planar
    normal[i] = eig.eigenvectors().col(0);
  }

  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  oxtsGuess(truth, from_frame, to_frame, &R, &t);
  double rms = 0;
  int inliers = 0;
  for (int it = 0; it < kIterations; ++it) {
    const double max_dist = it < 10 ? kNormalRadius_m : (it < 25 ? 0.4 : 0.25);
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    double sum2 = 0;
    inliers = 0;
    for (const Eigen::Vector3d& p : source) {
      const Eigen::Vector3d q = R * p + t;
      double best = max_dist * max_dist;
      size_t best_j = target.size();
      grid.forNear(q, [&](size_t j) {
        const double d2 = (target[j] - q).squaredNorm();
        if (d2 < best) best = d2, best_j = j;
      });
      if (best_j == target.size() || normal[best_j].isZero()) continue;
      const Eigen::Vector3d& nv = normal[best_j];
      const double r = nv.dot(q - target[best_j]);
      Eigen::Matrix<double, 6, 1> J;
      J << q.cross(nv), nv;
      const double w = std::abs(r) <= kHuber_m ? 1.0 : kHuber_m / std::abs(r);
      H += w * J * J.transpose();
      g += w * J * r;
      sum2 += r * r;
      ++inliers;
    }
    if (inliers < kMinInliers) return false;
    rms = std::sqrt(sum2 / inliers);
    const Eigen::Matrix<double, 6, 1> step = -H.ldlt().solve(g);
    const Eigen::Matrix3d dR = expSO3(step.head<3>());
    R = dR * R;
    t = dR * t + step.tail<3>();
    if (it >= 25 && step.head<3>().norm() < 1e-7 && step.tail<3>().norm() < 1e-5) break;
  }

  // Velodyne -> camera: p_C = A p_V + b, so R_C = A R A^T and d_C = A t + b - R_C b.
  const Eigen::Matrix3d& A = truth.R_VeloToC;
  const Eigen::Vector3d& b = truth.t_VeloToC;
  chord->from_frame = from_frame;
  chord->to_frame = to_frame;
  chord->R_C = A * R * A.transpose();
  chord->d_C = A * t + b - chord->R_C * b;
  const Eigen::AngleAxisd aa(chord->R_C);
  const Eigen::Matrix3d half = Eigen::AngleAxisd(0.5 * aa.angle(), aa.axis()).matrix();
  chord->dir_mid_C = (half.transpose() * chord->d_C).normalized();
  chord->rms_m = rms;
  chord->inliers = inliers;
  chord->yaw_rad = std::atan2(R(1, 0), R(0, 0));
  chord->distance_m = chord->d_C.norm();
  return true;
}

bool lidarChords(const std::string& drive_dir, const KittiDriveTruth& truth, int skew_sign,
                 std::vector<LidarChord>* chords, std::string* why) {
  chords->clear();
  std::vector<Eigen::Vector3f> previous, current;
  for (size_t k = 0; k < truth.roads.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%010lld.bin", static_cast<long long>(truth.roads[k].frame));
    const std::string path = drive_dir + "/velodyne_points/data/" + name;
    if (!readVelodyne(path, &current, why)) return false;
    correctVerticalAngle(&current);
    if (k > 0) {
      LidarChord c;
      if (!registerScans(previous, current, truth.roads[k - 1].frame, truth.roads[k].frame, truth,
                         skew_sign, &c)) {
        if (why) *why = path + ": registration with the previous scan failed";
        return false;
      }
      chords->push_back(c);
    }
    std::swap(previous, current);
  }
  return true;
}

Eigen::Vector3d meanChordDirection(const std::vector<LidarChord>& chords) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const LidarChord& c : chords) sum += c.dir_mid_C;
  return sum.norm() > 0 ? Eigen::Vector3d(sum.normalized()) : sum;
}

}  // namespace vcalib::test
