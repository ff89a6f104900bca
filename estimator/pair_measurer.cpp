// PairMeasurer: tracking -> t_c -> rectification -> road disparities -> R_e, theta, height.
#include "vcalib/estimator/pair_measurer.h"

#include <cmath>

#include <Eigen/Geometry>
#include <opencv2/core/utility.hpp>

namespace vcalib {

bool MeasurerOptions::isValid(std::string* why) const {
  if (!tracker.isValid(why) || !motion.isValid(why) || !rectify.isValid(why) ||
      !disparity.isValid(why) || !rotation.isValid(why))
    return false;
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (!(min_distance_m >= 0)) return fail("measurer.min_distance_m must be >= 0");
  if (!(max_yaw_rate_rad_s > 0)) return fail("measurer.max_yaw_rate_rad_s must be > 0");
  if (!(default_theta > 0)) return fail("measurer.default_theta must be > 0");
  return true;
}

struct PairMeasurer::Impl {
  Impl(const CameraModel& c, const MeasurerOptions& o)
      : camera(c), options(o), tracker(o.tracker), rectifier(c, o.rectify) {}

  CameraModel camera;
  MeasurerOptions options;
  FeatureTracker tracker;
  Rectifier rectifier;
  double last_theta = 0.0;  // last measured theta (flow prediction without speed)
  // The rectified current frame of the last pair (the previous frame of the next one).
  cv::Mat rect_last;
  int64_t rect_last_t_ns = -1;
  uint64_t rect_last_seq = 0;
  const uchar* rect_last_src = nullptr;  // pixels it was made from
  int rect_last_version = -1;

  PairMeasurement measure(const Frame& prev, const Frame& cur, const PairMotion& motion,
                          const Eigen::Matrix3d& R_prior_VtoC, double height_prior_m,
                          PairDiagnostics* diag);

  void rectifyCached(const Frame& f, cv::Mat* dst) {
    if (f.t_ns == rect_last_t_ns && f.sequence == rect_last_seq && f.gray.data == rect_last_src &&
        rect_last_version == rectifier.version() && !rect_last.empty()) {
      *dst = rect_last;
      return;
    }
    rectifier.rectify(f.gray, dst);
  }
};

PairMeasurer::PairMeasurer(const CameraModel& camera, const MeasurerOptions& options)
    : impl_(std::make_unique<Impl>(camera, options)) {}

PairMeasurer::~PairMeasurer() = default;

namespace {
double msSince(int64_t t0) {
  return 1e3 * static_cast<double>(cv::getTickCount() - t0) / cv::getTickFrequency();
}
}  // namespace

PairMeasurement PairMeasurer::measure(const Frame& prev, const Frame& cur, const PairMotion& motion,
                                      const Eigen::Matrix3d& R_prior_VtoC, double height_prior_m,
                                      PairDiagnostics* diag) {
  try {
    return impl_->measure(prev, cur, motion, R_prior_VtoC, height_prior_m, diag);
  } catch (const cv::Exception&) {  // OpenCV reports bad input by exception: not across layers
    impl_->rect_last.release();
    PairMeasurement out;
    out.rejection = "opencv_error";
    if (diag) {
      diag->measurement_ok = false;
      diag->rejection = out.rejection;
    }
    return out;
  }
}

PairMeasurement PairMeasurer::Impl::measure(const Frame& prev, const Frame& cur,
                                            const PairMotion& motion,
                                            const Eigen::Matrix3d& R_prior_VtoC,
                                            double height_prior_m, PairDiagnostics* diag) {
  Impl& im = *this;
  const CameraModel& cam = im.camera;
  const MeasurerOptions& o = im.options;
  PairMeasurement out;
  auto reject = [&](const std::string& reason) {
    out.ok = false;
    out.rejection = reason;
    if (diag) {
      diag->measurement_ok = false;
      diag->rejection = reason;
    }
    return out;
  };
  if (diag) *diag = PairDiagnostics{};
  out.t0_ns = prev.t_ns;
  out.t1_ns = cur.t_ns;
  const double yaw_rate_rad_s = motion.yaw_rate_known ? motion.yaw_rate_rad_s : 0.0;
  const bool vehicle_known = motion.speed_known && motion.yaw_rate_known;
  if (vehicle_known && motion.speed_m_s > 0.5)
    out.curvature_1_m = yaw_rate_rad_s / motion.speed_m_s;
  if (vehicle_known) out.lateral_accel_m_s2 = motion.speed_m_s * yaw_rate_rad_s;
  for (const Frame* f : {&prev, &cur})
    if (f->gray.empty() || f->gray.type() != CV_8UC1 || f->gray.cols != cam.width ||
        f->gray.rows != cam.height)
      return reject("bad_frame");
  if (!R_prior_VtoC.allFinite() || !(height_prior_m > 0)) return reject("bad_prior");
  if (motion.speed_known && !(motion.distance_m >= o.min_distance_m)) return reject("no_motion");
  if (std::abs(yaw_rate_rad_s) > o.max_yaw_rate_rad_s) return reject("turning");

  const Eigen::Vector3d r1_prior = R_prior_VtoC.col(0), r3_prior = R_prior_VtoC.col(2);
  const double focal = 0.5 * (cam.fx + cam.fy);
  int64_t t0 = diag ? cv::getTickCount() : 0;

  // 1. Tracks, seeded with the flow the prior predicts for road points.
  const double ds_pred =
      motion.speed_known ? motion.distance_m
                         : (im.last_theta > 0 ? im.last_theta : o.default_theta) * height_prior_m;
  // The rotation the CAN yaw rate predicts: the vehicle turns by psi about its up axis, so the
  // camera rotates by -psi about r3 (M_cur = R_e Rz(-psi) R_e^T M_prev + ...).
  const double dt_s = 1e-9 * static_cast<double>(cur.t_ns - prev.t_ns);
  const Eigen::Vector3d omega_prior = -yaw_rate_rad_s * dt_s * r3_prior;
  const Eigen::Matrix3d R_prior_pair = rotationExp(omega_prior);
  const FlowPrediction predict = [&](const cv::Point2f& p, cv::Point2f* q) {
    const Eigen::Vector2d m = cam.normalize({p.x, p.y});
    const Eigen::Vector3d ray(m.x(), m.y(), 1.0);
    const double up = r3_prior.dot(ray);
    // Road points move by the predicted translation, points above the horizon by the rotation.
    const Eigen::Vector3d M1 =
        up < -1e-3
            ? Eigen::Vector3d(R_prior_pair * ray * (-height_prior_m / up) - ds_pred * r1_prior)
            : Eigen::Vector3d(R_prior_pair * ray);
    Eigen::Vector2d px;
    if (!cam.projectPoint(M1, &px)) return false;
    *q = cv::Point2f(static_cast<float>(px.x()), static_cast<float>(px.y()));
    return true;
  };
  const Tracks tracks = im.tracker.track(prev, cur, predict);
  std::vector<Eigen::Vector2d> m0(tracks.prev_px.size()), m1(tracks.cur_px.size());
  for (size_t i = 0; i < m0.size(); ++i) {
    m0[i] = cam.normalize({tracks.prev_px[i].x, tracks.prev_px[i].y});
    m1[i] = cam.normalize({tracks.cur_px[i].x, tracks.cur_px[i].y});
  }
  if (diag) {
    diag->stage_ms[0] = msSince(t0);
    t0 = cv::getTickCount();
  }

  // 2. Rotation and motion direction (eq. 15 after derotation, docs/estimator.md section 2).
  // Without vehicle data (speed and yaw rate) the pair's rotation comes from the images.
  PairMotionOptions motion_options = o.motion;
  motion_options.refine_rotation = o.motion.refine_rotation || !vehicle_known;
  const PairMotionResult pm =
      estimatePairMotion(m0, m1, focal, omega_prior, r3_prior, dt_s, -r1_prior, motion_options);
  const TranslationResult& tr = pm.translation;
  out.epipolar_tracks = static_cast<int>(m0.size());
  out.epipolar_inliers = tr.inliers;
  if (diag) {
    for (size_t i = 0; i < m0.size(); ++i) {
      diag->flow_prev_px.emplace_back(tracks.prev_px[i].x, tracks.prev_px[i].y);
      diag->flow_cur_px.emplace_back(tracks.cur_px[i].x, tracks.cur_px[i].y);
    }
    diag->flow_inlier = tr.inlier;
    diag->stage_ms[1] = msSince(t0);
    t0 = cv::getTickCount();
  }
  if (!pm.ok) return reject(pm.rejection);
  out.t_c = tr.t_c;
  out.omega_c = pm.omega_seen_c;  // the rotation measured under the CAN prior
  if (pm.omega_tracks_c && dt_s > 0)
    out.rate_v_rad_s = -R_prior_VtoC.transpose() * *pm.omega_tracks_c / dt_s;

  // 3. Rectification around the motion direction, road ROI from the prior.
  const Eigen::Vector3d r1_rect =
      o.rectify_with_pair_direction ? Eigen::Vector3d(-tr.t_c) : r1_prior;
  std::string why;
  if (!im.rectifier.update(r1_rect, R_prior_VtoC, height_prior_m, &why)) return reject(why);
  const RectificationMaps& maps = im.rectifier.maps();
  const VirtualCamera& V = maps.virt;
  if (diag) diag->road_roi_px = maps.roi_px;
  cv::Mat rect_prev, rect_cur;
  im.rectifyCached(prev, &rect_prev);
  im.rectifier.rectify(cur.gray, &rect_cur);
  im.rect_last = rect_cur;
  im.rect_last_t_ns = cur.t_ns;
  im.rect_last_seq = cur.sequence;
  im.rect_last_src = cur.gray.data;
  im.rect_last_version = im.rectifier.version();

  // 4. Road disparities, predicted from speed, prior height and prior road normal.
  std::optional<DisparityPrediction> pred;
  if (motion.speed_known) {
    const Eigen::Vector3d x = V.R_T.col(0);
    const Eigen::Vector3d r3p = (r3_prior - r3_prior.dot(x) * x).normalized();
    const Eigen::Vector3d n = V.R_T.transpose() * r3p;
    const double theta = motion.distance_m / height_prior_m;
    pred = DisparityPrediction{theta * n.y(), V.f * theta * n.z() - theta * n.y() * V.cv};
  }
  DisparityStats dstats;
  const std::vector<RoadMatch> matches =
      matchRoadFeatures(rect_prev, rect_cur, maps.valid, pred, o.disparity, &dstats);
  std::vector<Eigen::Vector3d> ray0(matches.size()), ray1(matches.size());
  for (size_t i = 0; i < matches.size(); ++i) {
    // Derotated into the mid frame, where the pair's motion is the translation road_t_c.
    ray0[i] = pm.road_R_half * V.ray(matches[i].x, matches[i].y);
    ray1[i] = pm.road_R_half.transpose() * V.ray(matches[i].x + matches[i].d, matches[i].y);
  }
  if (diag) {
    diag->stage_ms[2] = msSince(t0);
    t0 = cv::getTickCount();
  }

  // 5. Rotation and theta from the road features (eq. 26-40), height (eq. 32).
  const RoadRotationResult rr =
      estimateRoadRotation(pm.road_t_c, V.R_T.col(2), ray0, ray1, V.f, o.rotation);
  out.road_features = rr.features;
  out.road_inliers = rr.inliers;
  if (diag) {
    for (size_t i = 0; i < matches.size(); ++i) {
      Eigen::Vector2d a, b;
      if (!cam.projectPoint(pm.road_R_half.transpose() * ray0[i], &a) ||
          !cam.projectPoint(pm.road_R_half * ray1[i], &b))
        continue;
      diag->road_prev_px.push_back(a);
      diag->road_cur_px.push_back(b);
      diag->road_inlier.push_back(rr.inlier[i]);
    }
    diag->stage_ms[3] = msSince(t0);
  }
  if (!rr.ok) return reject(rr.rejection);
  // The road's normal about the pair's motion direction (the same as the road stage's unless the
  // road stage was derotated differently: pair_rotation_source vehicle).
  const std::optional<Eigen::Matrix3d> R_VtoC = motionAlignedFrame(tr.t_c, rr.R_VtoC.col(2));
  if (!R_VtoC) return reject("rotation_degenerate");
  out.R_VtoC = *R_VtoC;
  out.theta = rr.theta;
  out.residual_px = rr.residual_px;
  im.last_theta = rr.theta;
  if (motion.speed_known) out.height_m = heightFromTheta(motion.distance_m, rr.theta);
  PairFeatures& pf = out.features;
  // The feature-level filter relinearises the whole pair about one derotation: the road stage's
  // (with the tracks derotated by the vehicle's yaw alone its road model misses the body pitch).
  pf.R_half = pm.road_R_half;
  pf.focal_px = focal;
  for (size_t i = 0; i < m0.size(); ++i)
    if (tr.inlier[i]) {
      pf.track_prev.push_back(m0[i]);
      pf.track_cur.push_back(m1[i]);
    }
  pf.track_rms_px = tr.rms_px;
  pf.virt = V;
  for (size_t i = 0; i < matches.size(); ++i)
    if (rr.inlier[i]) pf.road.push_back(matches[i]);
  pf.road_rms_px = rr.residual_px;
  pf.speed_known = motion.speed_known;
  pf.distance_m = motion.distance_m;
  pf.theta = rr.theta;
  out.ok = true;
  if (diag) diag->measurement_ok = true;
  return out;
}

}  // namespace vcalib
