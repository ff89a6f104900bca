// Synthetic straight-driving scenes for the exact-math tests: random mountings, road and 3-D
// points, their normalised projections before and after a forward motion.
#pragma once

#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vcalib/estimator/mounting.h"

namespace vcalib::test {

/// One random mounting around a base (front, left side, rear) and height.
struct SyntheticMount {
  Eigen::Matrix3d R_VtoC;
  double height_m;
};

/// base_yaw_deg / base_pitch_deg +- 10 degrees in yaw, pitch and roll; height 0.8..2.0 m.
inline SyntheticMount randomMount(std::mt19937_64& rng, double base_yaw_deg,
                                  double base_pitch_deg) {
  std::uniform_real_distribution<double> u(-10, 10), hh(0.8, 2.0);
  MountingAngles a{base_yaw_deg + u(rng), base_pitch_deg + u(rng), u(rng)};
  return {rotationFromMounting(a), hh(rng)};
}

/// Correspondences in normalised coordinates (x/z, y/z) before and after the motion.
struct SyntheticPairs {
  std::vector<Eigen::Vector2d> m_prev, m_cur;
  std::vector<Eigen::Vector3d> P_prev;  ///< camera-frame points before the motion
};

/// Moves camera-frame points by a forward vehicle motion of distance_m: M' = M - ds r1.
inline SyntheticPairs moveAndProject(const std::vector<Eigen::Vector3d>& P,
                                     const Eigen::Matrix3d& R_VtoC, double distance_m) {
  SyntheticPairs s;
  const Eigen::Vector3d r1 = R_VtoC.col(0);
  for (const Eigen::Vector3d& M : P) {
    const Eigen::Vector3d M1 = M - distance_m * r1;
    if (!(M.z() > 0.5) || !(M1.z() > 0.5)) continue;
    const Eigen::Vector2d a = M.head<2>() / M.z(), b = M1.head<2>() / M1.z();
    if (a.cwiseAbs().maxCoeff() > 0.8 || b.cwiseAbs().maxCoeff() > 0.8) continue;  // in view
    s.m_prev.push_back(a);
    s.m_cur.push_back(b);
    s.P_prev.push_back(M);
  }
  return s;
}

/// Random visible road points (camera frame), road range 1.5..15 m from the camera foot.
inline std::vector<Eigen::Vector3d> randomRoadPoints(std::mt19937_64& rng,
                                                     const SyntheticMount& mnt, int n) {
  std::uniform_real_distribution<double> uv(-0.7, 0.7);
  std::vector<Eigen::Vector3d> P;
  const Eigen::Vector3d r3 = mnt.R_VtoC.col(2);
  for (int tries = 0; tries < 200 * n && static_cast<int>(P.size()) < n; ++tries) {
    // One draw per statement: the order of a call's arguments is unspecified (GCC draws the last
    // one first on x86-64, the first one first on arm64); this is the x86-64 order.
    const double v = uv(rng);
    const double u = uv(rng);
    const Eigen::Vector3d ray(u, v, 1.0);
    const double up = r3.dot(ray);
    if (!(up < -1e-3)) continue;
    const Eigen::Vector3d M = ray * (-mnt.height_m / up);
    const Eigen::Vector3d M_v = mnt.R_VtoC.transpose() * M;  // relative to the camera centre
    if (M_v.head<2>().norm() > 15 || M_v.head<2>().norm() < 1.5) continue;
    P.push_back(M);
  }
  return P;
}

/// Random points in front of the camera (walls, vehicles): depth 3..40 m.
inline std::vector<Eigen::Vector3d> randomScenePoints(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> uv(-0.7, 0.7), z(3, 40);
  std::vector<Eigen::Vector3d> P;
  for (int i = 0; i < n; ++i) {
    const double d = z(rng);
    const double y = uv(rng);  // one draw per statement, in x86-64's order (randomRoadPoints)
    const double x = uv(rng);
    P.emplace_back(x * d, y * d, d);
  }
  return P;
}

}  // namespace vcalib::test
