// Virtual camera selection, rectification maps (distortion folded in) and their cache.
#include "vcalib/estimator/rectification.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

namespace vcalib {

namespace {
constexpr double kDeg = M_PI / 180.0;

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}
}  // namespace

bool RectifyOptions::isValid(std::string* why) const {
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (roi_min_range_m && !(*roi_min_range_m >= 0))
    return fail("rectify.roi_min_range_m must be >= 0");
  if (roi_max_range_m && !(*roi_max_range_m > roi_min_range_m.value_or(0.0)))
    return fail("rectify.roi_max_range_m must be > roi_min_range_m and > 0");
  if (roi_max_lateral_m && !(*roi_max_lateral_m > 0))
    return fail("rectify.roi_max_lateral_m must be > 0");
  if (!roi_rule.isValid(why)) return false;
  if (max_width_px < 32 || max_height_px < 32)
    return fail("rectify.max_width_px and max_height_px must be >= 32");
  if (!(image_margin_px >= 0)) return fail("rectify.image_margin_px must be >= 0");
  if (!(rebuild_angle_deg >= 0)) return fail("rectify.rebuild_angle_deg must be >= 0");
  if (!(rebuild_height_frac >= 0)) return fail("rectify.rebuild_height_frac must be >= 0");
  return true;
}

Eigen::Vector3d VirtualCamera::ray(double x, double y) const {
  return R_T * Eigen::Vector3d((x - cu) / f, (y - cv) / f, 1.0);
}

std::optional<VirtualCamera> chooseVirtualCamera(const CameraModel& camera,
                                                 const Eigen::Vector3d& r1_C,
                                                 const Eigen::Matrix3d& R_prior_VtoC,
                                                 double height_prior_m, const RectifyOptions& o,
                                                 std::vector<Eigen::Vector2d>* roi_px,
                                                 std::string* why, RoadRoi* roi_out) {
  auto fail = [&](const char* reason) -> std::optional<VirtualCamera> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (!(height_prior_m > 0) || !(r1_C.norm() > 0) || !r1_C.allFinite()) return fail("bad_prior");
  const std::optional<RoadRoi> roi =
      deriveRoadRoi(camera, R_prior_VtoC, height_prior_m, o.roi_rule, o.givenRoi(), why);
  if (!roi) return std::nullopt;
  const double r_max = maxUndistortedRadius(camera);
  // Visible road ROI points on a polar grid around the camera foot.
  std::vector<Eigen::Vector3d> rays;
  std::vector<cv::Point2f> pixels;
  constexpr int kRanges = 24, kAzimuths = 72;
  for (int i = 0; i < kRanges; ++i) {
    const double rho =
        roi->min_range_m + (roi->max_range_m - roi->min_range_m) * i / (kRanges - 1.0);
    for (int k = 0; k < kAzimuths; ++k) {
      const double az = 2 * M_PI * k / kAzimuths;
      const Eigen::Vector3d M_v(rho * std::cos(az), rho * std::sin(az), 0.0);
      if (std::abs(M_v.y()) > roi->max_lateral_m) continue;
      const Eigen::Vector3d M_c = R_prior_VtoC * (M_v - Eigen::Vector3d(0, 0, height_prior_m));
      const std::optional<Eigen::Vector2d> px = pixelInImage(camera, M_c, o.image_margin_px, r_max);
      if (!px) continue;
      rays.push_back(M_c.normalized());
      pixels.emplace_back(static_cast<float>(px->x()), static_cast<float>(px->y()));
    }
  }
  if (rays.size() < 3) return fail("no_road_in_view");
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  for (const auto& r : rays) axis += r;
  const Eigen::Vector3d x = r1_C.normalized();
  Eigen::Vector3d z = axis - axis.dot(x) * x;
  if (!(z.norm() > 1e-6 * axis.norm())) return fail("no_road_in_view");
  z.normalize();
  VirtualCamera v;
  v.R_T.col(0) = x;
  v.R_T.col(1) = z.cross(x);
  v.R_T.col(2) = z;
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  int used = 0;
  for (const auto& r : rays) {
    const Eigen::Vector3d p = v.R_T.transpose() * r;
    if (!(p.z() > 0.05)) continue;  // keep the virtual field of view below ~87 degrees
    umin = std::min(umin, p.x() / p.z()), umax = std::max(umax, p.x() / p.z());
    vmin = std::min(vmin, p.y() / p.z()), vmax = std::max(vmax, p.y() / p.z());
    ++used;
  }
  if (used < 3 || !(umax > umin) || !(vmax > vmin)) return fail("no_road_in_view");
  v.f = std::min(o.max_width_px / (umax - umin), o.max_height_px / (vmax - vmin));
  v.width = std::clamp(static_cast<int>(std::ceil((umax - umin) * v.f)), 16, o.max_width_px);
  v.height = std::clamp(static_cast<int>(std::ceil((vmax - vmin) * v.f)), 16, o.max_height_px);
  v.cu = -umin * v.f;
  v.cv = -vmin * v.f;
  if (roi_out) *roi_out = *roi;
  if (roi_px) {
    std::vector<cv::Point2f> hull;
    cv::convexHull(pixels, hull);
    roi_px->clear();
    for (const auto& p : hull) roi_px->emplace_back(p.x, p.y);
  }
  return v;
}

RectificationMaps buildRectificationMaps(const CameraModel& camera, const VirtualCamera& virt,
                                         const Eigen::Vector3d& road_up_C, double margin_px) {
  RectificationMaps m;
  m.virt = virt;
  const double r_max = maxUndistortedRadius(camera);
  cv::Mat map_x(virt.height, virt.width, CV_32FC1), map_y(virt.height, virt.width, CV_32FC1);
  m.valid = cv::Mat::zeros(virt.height, virt.width, CV_8UC1);
  for (int y = 0; y < virt.height; ++y) {
    float* mx = map_x.ptr<float>(y);
    float* my = map_y.ptr<float>(y);
    uint8_t* ok = m.valid.ptr<uint8_t>(y);
    for (int x = 0; x < virt.width; ++x) {
      mx[x] = -1.f, my[x] = -1.f;
      const Eigen::Vector3d r = virt.ray(x, y);
      if (!(r.dot(road_up_C) < 0)) continue;
      const std::optional<Eigen::Vector2d> px = pixelInImage(camera, r, margin_px, r_max);
      if (!px) continue;
      mx[x] = static_cast<float>(px->x()), my[x] = static_cast<float>(px->y());
      ok[x] = 255;
    }
  }
  cv::convertMaps(map_x, map_y, m.map1, m.map2, CV_16SC2);
  return m;
}

Rectifier::Rectifier(const CameraModel& camera, const RectifyOptions& options)
    : camera_(camera), options_(options) {}

bool Rectifier::update(const Eigen::Vector3d& r1_C, const Eigen::Matrix3d& R_prior_VtoC,
                       double height_prior_m, std::string* why) {
  const Eigen::Vector3d r3 = R_prior_VtoC.col(2);
  const double thr = options_.rebuild_angle_deg * kDeg;
  if (version_ > 0 && angleBetween(r1_C, r1_) <= thr && angleBetween(r3, r3_) <= thr &&
      std::abs(height_prior_m - height_) <= options_.rebuild_height_frac * height_)
    return true;
  std::vector<Eigen::Vector2d> roi_px;
  RoadRoi roi;
  const auto virt = chooseVirtualCamera(camera_, r1_C, R_prior_VtoC, height_prior_m, options_,
                                        &roi_px, why, &roi);
  if (!virt) return false;
  maps_ = buildRectificationMaps(camera_, *virt, r3, options_.image_margin_px);
  maps_.roi = roi;
  maps_.roi_px = std::move(roi_px);
  r1_ = r1_C.normalized();
  r3_ = r3;
  height_ = height_prior_m;
  ++version_;
  return true;
}

void Rectifier::rectify(const cv::Mat& src, cv::Mat* dst) const {
  cv::remap(src, *dst, maps_.map1, maps_.map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar(0));
}

}  // namespace vcalib
