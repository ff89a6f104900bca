// Reading `vcalib replay` result JSON in tests: the parsed file and its R_e matrix.
#pragma once

#include <fstream>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace vcalib::test {

inline nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

/// The result's "R_e" (3x3, row-major nested arrays).
inline Eigen::Matrix3d resultRotation(const nlohmann::json& r) {
  Eigen::Matrix3d R;
  for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = r["R_e"][i / 3][i % 3].get<double>();
  return R;
}

}  // namespace vcalib::test
