// Camera intrinsics files: OpenCV FileStorage YAML and ROS camera_info YAML (read), OpenCV (write).
#include "vcalib/drivers/recorded/intrinsics.h"

#include <cmath>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <opencv2/core/persistence.hpp>

#include "vcalib/drivers/recorded/text_file.h"

namespace vcalib::recorded {
namespace {

bool fail(std::string* why, const std::string& msg) {
  if (why) *why = msg;
  return false;
}

// Fills the model from a row-major 3x3 K and distortion coefficients; checks what the model
// cannot represent. `where` is "file: " and the keys are named in the messages.
bool fillModel(const std::vector<double>& K, const std::vector<double>& D, int width, int height,
               const std::string& where, CameraModel* camera, std::string* why) {
  for (double v : K)
    if (!std::isfinite(v)) return fail(why, where + "camera_matrix: values must be finite");
  if (K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1)
    return fail(why, where + "camera_matrix: not of the form [fx 0 cx; 0 fy cy; 0 0 1]");
  if (K[1] != 0) return fail(why, where + "camera_matrix: skew (element 0,1) is not supported");
  const size_t n = D.size();
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
    return fail(why, where + "distortion_coefficients: " + std::to_string(n) +
                         " values (expected 4, 5, 8, 12 or 14)");
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(D[i])) return fail(why, where + "distortion_coefficients: not finite");
    if (i >= 5 && D[i] != 0)
      return fail(why, where + "distortion_coefficients: coefficient " + std::to_string(i + 1) +
                           " is non-zero; only k1 k2 p1 p2 k3 are supported");
  }
  const CameraModel c = cameraFromMatrices(width, height, K, D);
  std::string problem;
  if (!c.isValid(&problem)) return fail(why, where + problem);
  *camera = c;
  return true;
}

bool parseOpenCv(const std::string& text, const std::string& name, CameraModel* camera,
                 std::string* why) {
  const std::string where = name + ": ";
  try {
    cv::FileStorage fs(
        text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) return fail(why, where + "not a readable OpenCV FileStorage file");
    auto readInt = [&](const char* key, int* v) {
      const cv::FileNode node = fs[key];
      if (node.empty()) return fail(why, where + "key " + key + " is missing");
      if (!node.isInt()) return fail(why, where + "key " + key + " is not an integer");
      *v = static_cast<int>(node);
      return true;
    };
    auto readMat = [&](const char* key, std::vector<double>* v) {
      const cv::FileNode node = fs[key];
      if (node.empty()) return fail(why, where + "key " + key + " is missing");
      cv::Mat m;
      node >> m;
      if (m.empty() || m.channels() != 1)
        return fail(why, where + "key " + key + " is not an !!opencv-matrix");
      m.convertTo(m, CV_64F);
      v->assign(m.begin<double>(), m.end<double>());
      if (std::string(key) == "camera_matrix") {
        if (m.rows == 3 && m.cols == 3) return true;
        return fail(why, where + "key camera_matrix is " + std::to_string(m.rows) + "x" +
                             std::to_string(m.cols) + ", expected 3x3");
      }
      if (m.rows != 1 && m.cols != 1)
        return fail(why, where + "key " + key + " must be a row or column vector");
      return true;
    };
    int width = 0, height = 0;
    std::vector<double> K, D;
    if (!readInt("image_width", &width) || !readInt("image_height", &height)) return false;
    if (!readMat("camera_matrix", &K)) return false;
    if (!readMat("distortion_coefficients", &D)) return false;
    return fillModel(K, D, width, height, where, camera, why);
  } catch (const cv::Exception& e) {
    return fail(why, where + "OpenCV FileStorage: " + e.what());
  }
}

std::string lineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? std::to_string(mark.line + 1) + ": " : std::string();
}

bool parseRos(const std::string& text, const std::string& name, CameraModel* camera,
              std::string* why) {
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsMap())
      return fail(why, name + ": neither OpenCV FileStorage nor ROS camera_info YAML");
    auto missing = [&](const std::string& key) {
      return fail(why, name + ": key " + key + " is missing");
    };
    auto at = [&](const YAML::Node& node) { return name + ":" + lineOf(node); };
    auto readInt = [&](const char* key, int* v) {
      const YAML::Node node = root[key];
      if (!node) return missing(key);
      try {
        *v = node.as<int>();
      } catch (const YAML::Exception&) {
        return fail(why, at(node) + "key " + key + " is not an integer");
      }
      return true;
    };
    auto readData = [&](const char* key, std::vector<double>* v) {
      const YAML::Node node = root[key];
      if (!node) return missing(key);
      const YAML::Node data = node.IsMap() ? node["data"] : YAML::Node();
      if (!data || !data.IsSequence())
        return fail(why, at(node) + "key " + key + ".data is missing or not a list");
      try {
        for (const auto& item : data) v->push_back(item.as<double>());
      } catch (const YAML::Exception&) {
        return fail(why, at(data) + "key " + key + ".data holds a value that is not a number");
      }
      for (const char* dim : {"rows", "cols"}) {
        if (!node[dim]) continue;
        int n = 0;
        try {
          n = node[dim].as<int>();
        } catch (const YAML::Exception&) {
          return fail(why, at(node[dim]) + "key " + key + "." + dim + " is not an integer");
        }
        if (n <= 0) return fail(why, at(node[dim]) + "key " + key + "." + dim + " must be > 0");
      }
      if (node["rows"] && node["cols"] &&
          static_cast<size_t>(node["rows"].as<int>()) * node["cols"].as<int>() != v->size())
        return fail(why, at(data) + "key " + key + ": rows x cols does not match the data size");
      return true;
    };
    int width = 0, height = 0;
    std::vector<double> K, D;
    if (!readInt("image_width", &width) || !readInt("image_height", &height)) return false;
    if (!readData("camera_matrix", &K)) return false;
    if (K.size() != 9)
      return fail(why, at(root["camera_matrix"]) + "key camera_matrix.data has " +
                           std::to_string(K.size()) + " values, expected 9");
    const YAML::Node model = root["distortion_model"];
    if (!model) return missing("distortion_model");
    const std::string model_name = model.IsScalar() ? model.Scalar() : std::string();
    if (model_name != "plumb_bob" && model_name != "rational_polynomial")
      return fail(why, at(model) + "key distortion_model " + quoted(model_name) +
                           " is not supported (plumb_bob, rational_polynomial)");
    if (!readData("distortion_coefficients", &D)) return false;
    return fillModel(K, D, width, height, name + ": ", camera, why);
  } catch (const YAML::Exception& e) {
    return fail(why, name + ":" + std::to_string(e.mark.line + 1) + ":" +
                         std::to_string(e.mark.column + 1) + ": YAML: " + e.msg);
  }
}

}  // namespace

bool parseIntrinsics(const std::string& text, const std::string& name, CameraModel* camera,
                     std::string* why) {
  const bool opencv = text.rfind("%YAML:", 0) == 0 || text.find("!!opencv-matrix") != text.npos;
  return opencv ? parseOpenCv(text, name, camera, why) : parseRos(text, name, camera, why);
}

bool loadIntrinsics(const std::string& path, CameraModel* camera, std::string* why) {
  std::string text;
  if (!readTextFile(path, &text, why)) return false;
  return parseIntrinsics(text, path, camera, why);
}

bool saveIntrinsicsOpenCv(const std::string& path, const CameraModel& camera, std::string* why) {
  std::string problem;
  if (!camera.isValid(&problem)) return fail(why, path + ": not written: " + problem);
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) return fail(why, path + ": cannot open for writing");
    fs << "image_width" << camera.width << "image_height" << camera.height;
    fs << "camera_matrix" << cv::Mat(cv::Matx33d(camera.K()));
    fs << "distortion_coefficients" << cv::Mat(camera.distCoeffs());
    fs.release();
  } catch (const cv::Exception& e) {
    return fail(why, path + ": OpenCV FileStorage: " + e.what());
  }
  return true;
}

CameraModel cameraFromMatrices(int width, int height, const std::vector<double>& K,
                               const std::vector<double>& D) {
  CameraModel c;
  c.width = width;
  c.height = height;
  c.fx = K[0];
  c.cx = K[2];
  c.fy = K[4];
  c.cy = K[5];
  c.k1 = D[0];
  c.k2 = D[1];
  c.p1 = D[2];
  c.p2 = D[3];
  c.k3 = D.size() >= 5 ? D[4] : 0.0;
  return c;
}

bool checkImageSize(const CameraModel& camera, int width, int height, const std::string& where,
                    std::string* why) {
  if (width == camera.width && height == camera.height) return true;
  return fail(why, where + ": image is " + std::to_string(width) + "x" + std::to_string(height) +
                       " but the intrinsics are for " + std::to_string(camera.width) + "x" +
                       std::to_string(camera.height));
}

}  // namespace vcalib::recorded
