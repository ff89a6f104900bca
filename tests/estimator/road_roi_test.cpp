// Tests of the road ROI derivation (near limit from visibility, far from the resolution ratio).
#include "vcalib/estimator/road_roi.h"

#include <cmath>

#include <gtest/gtest.h>

#include "vcalib/estimator/mounting.h"

namespace vcalib {
namespace {

constexpr double kDeg = M_PI / 180.0;

CameraModel pinhole(int w, int h, double f, double k1 = 0.0) {
  CameraModel c;
  c.width = w, c.height = h;
  c.fx = c.fy = f, c.cx = (w - 1) / 2.0, c.cy = (h - 1) / 2.0;
  c.k1 = k1;
  return c;
}

// Horizontal distance of the road point seen at the pixel straight below the principal point,
// margin rows above the last row, for a camera pitched down by pitch_deg (no roll): from the
// pixel's undistorted ray, independently of the derivation's grid search.
double distanceAtBottomCentre(const CameraModel& c, double pitch_deg, double height_m,
                              double margin_px) {
  const Eigen::Vector2d n = c.normalize({c.cx, c.height - 1 - margin_px});
  return height_m / std::tan(pitch_deg * kDeg + std::atan(n.y()));
}

// The documented far rule: slant distance sqrt(ratio) times the near one.
double farOf(double near_m, double height_m, double ratio) {
  return std::sqrt(ratio * (near_m * near_m + height_m * height_m) - height_m * height_m);
}

std::optional<RoadRoi> derive(const CameraModel& c, const MountingAngles& a, double height_m,
                              const RoadRoiLimits& given = {}, std::string* why = nullptr) {
  return deriveRoadRoi(c, rotationFromMounting(a), height_m, RoadRoiRule{}, given, why);
}

// GIVEN the simulator's front camera (640x480, f 576 px, pitched 5 deg down, 1.4 m) and a
//   barrel-distorted one (k1 -0.25) on the same mounting
// WHEN the ROI is derived
// THEN the near limit is the distance seen 2% of the height above the bottom edge (distortion
//   included: the distorted camera sees nearer road), the far limit follows the resolution
//   ratio, and the lateral limit is what the camera sees across at the far limit
TEST(RoadRoi, FrontCameraNearFromTheBottomRowsFarFromTheResolution) {
  const RoadRoiRule rule;
  for (const double k1 : {0.0, -0.25}) {
    const CameraModel cam = pinhole(640, 480, 576, k1);
    const double near = distanceAtBottomCentre(cam, 5.0, 1.4, rule.edge_margin_frac * 480);
    std::string why;
    const auto roi = derive(cam, {0, 5, 0}, 1.4, {}, &why);
    ASSERT_TRUE(roi) << why;
    EXPECT_NEAR(roi->min_range_m, near, 0.011 * near) << "k1 " << k1;  // 1% search steps
    EXPECT_NEAR(roi->max_range_m, farOf(roi->min_range_m, 1.4, rule.max_resolution_ratio), 1e-9);
    // Lateral: what is seen across at the far limit, about far * sin(29 deg) (half the
    // pinhole's horizontal field of view; wider with barrel distortion), below the 4 m cap.
    EXPECT_LE(roi->max_lateral_m, rule.max_lateral_m);
    EXPECT_GT(roi->max_lateral_m, 0.9 * roi->max_range_m * std::sin(29 * kDeg));
    if (k1 == 0.0) {
      EXPECT_LT(roi->max_lateral_m, 1.1 * roi->max_range_m * std::sin(29 * kDeg));
    }
  }
  const double pinhole_near = derive(pinhole(640, 480, 576), {0, 5, 0}, 1.4)->min_range_m;
  EXPECT_LT(derive(pinhole(640, 480, 576, -0.25), {0, 5, 0}, 1.4)->min_range_m, pinhole_near);
  EXPECT_NEAR(pinhole_near, 2.8, 0.1);  // sanity: the road from ~2.8 m, as sketched by hand
}

// GIVEN KITTI's grey camera 0 (calib_cam_to_cam.txt of 2011_09_26: P_rect_00 fx 721.5 px,
//   cy 172.9 px, 1242x375) at 1.65 m, pitched 0 and 1 deg down
// WHEN the ROI is derived
// THEN it is about 6-16 m, near the 5-20 m that works when set by hand
TEST(RoadRoi, KittiCameraGetsTheRoadFromAboutSixToSixteenMetres) {
  CameraModel cam = pinhole(1242, 375, 721.5377);
  cam.cx = 609.5593, cam.cy = 172.854;
  for (const double pitch : {0.0, 1.0}) {
    std::string why;
    const auto roi = derive(cam, {0, pitch, 0}, 1.65, {}, &why);
    ASSERT_TRUE(roi) << why;
    EXPECT_NEAR(roi->min_range_m, distanceAtBottomCentre(cam, pitch, 1.65, 0.02 * 375),
                0.011 * roi->min_range_m);
    EXPECT_GT(roi->min_range_m, 5.0);
    EXPECT_LT(roi->min_range_m, 6.5);
    EXPECT_GT(roi->max_range_m, 14.0);
    EXPECT_LE(roi->max_range_m, 20.0);
  }
}

// GIVEN side (yaw +-90, pitched 30 deg down, 1.0 m) and rear (yaw 180, 20 deg down, 1.1 m)
//   cameras, 640x480, f 384 px
// WHEN the ROI is derived
// THEN the near limit is the distance seen at the bottom centre in the camera's own direction,
//   the far limit follows from it, and the side camera's lateral limit is its far limit (it looks
//   along VCS y), the rear camera's what it sees of the road across, below both
TEST(RoadRoi, SideAndRearCamerasLookTheirOwnWay) {
  const CameraModel cam = pinhole(640, 480, 384);
  const RoadRoiRule rule;
  struct Mount {
    MountingAngles angles;
    double height_m;
  };
  for (const Mount& m :
       {Mount{{90, 30, 0}, 1.0}, Mount{{-90, 30, 0}, 1.0}, Mount{{180, 20, 0}, 1.1}}) {
    std::string why;
    const auto roi = derive(cam, m.angles, m.height_m, {}, &why);
    ASSERT_TRUE(roi) << why;
    const double near = distanceAtBottomCentre(cam, m.angles.pitch_deg, m.height_m, 0.02 * 480);
    EXPECT_NEAR(roi->min_range_m, near, 0.011 * near) << m.angles.yaw_deg;
    const double far = farOf(roi->min_range_m, m.height_m, rule.max_resolution_ratio);
    EXPECT_NEAR(roi->max_range_m, far, 1e-9);
    if (m.angles.yaw_deg != 180) {
      EXPECT_NEAR(roi->max_lateral_m, std::min(far, rule.max_lateral_m), 0.01 * far);
    } else {
      // Half the horizontal field of view is 39.8 deg (a little more on the road below the
      // principal point, whose depth includes the height): about far * sin(40 deg) across.
      EXPECT_GT(roi->max_lateral_m, far * std::sin(35 * kDeg));
      EXPECT_LT(roi->max_lateral_m, far * std::sin(45 * kDeg));
    }
  }
}

// GIVEN the front camera and explicit limits, one at a time
// WHEN the ROI is derived
// THEN each given limit is kept and the others derived (the far one from the nearest road seen
//   beyond the given near limit), and a far limit before the visible road is no_road_in_view
TEST(RoadRoi, GivenLimitsOverrideEachIndependently) {
  const CameraModel cam = pinhole(640, 480, 576);
  const MountingAngles a{0, 5, 0};
  const RoadRoi derived = *derive(cam, a, 1.4);
  const RoadRoi near = *derive(cam, a, 1.4, {5.0, {}, {}});
  EXPECT_DOUBLE_EQ(near.min_range_m, 5.0);
  EXPECT_NEAR(near.max_range_m, farOf(5.0, 1.4, RoadRoiRule{}.max_resolution_ratio), 0.02 * 5);
  const RoadRoi below = *derive(cam, a, 1.4, {1.0, {}, {}});  // nearer than the camera sees
  EXPECT_DOUBLE_EQ(below.min_range_m, 1.0);
  EXPECT_NEAR(below.max_range_m, derived.max_range_m, 0.011 * derived.max_range_m);
  const RoadRoi far = *derive(cam, a, 1.4, {{}, 12.0, {}});
  EXPECT_DOUBLE_EQ(far.min_range_m, derived.min_range_m);
  EXPECT_DOUBLE_EQ(far.max_range_m, 12.0);
  const RoadRoi lateral = *derive(cam, a, 1.4, {{}, {}, 2.0});
  EXPECT_DOUBLE_EQ(lateral.min_range_m, derived.min_range_m);
  EXPECT_DOUBLE_EQ(lateral.max_lateral_m, 2.0);
  std::string why;
  EXPECT_FALSE(derive(cam, a, 1.4, {{}, 2.0, {}}, &why));
  EXPECT_EQ(why, "no_road_in_view");
}

// GIVEN cameras pitched 30 and 20 deg up (no road within the 30 m cap in view), one pitched
//   19 deg up (the road from 29 m on), and a zero height
// WHEN the ROI is derived THEN no_road_in_view, the far limit capped at 30 m, bad_prior
TEST(RoadRoi, NoRoadInViewAndTheFarCap) {
  const CameraModel cam = pinhole(640, 480, 576);
  std::string why;
  EXPECT_FALSE(derive(cam, {0, -30, 0}, 1.4, {}, &why));
  EXPECT_EQ(why, "no_road_in_view");
  // Pitched 20 deg up the bottom rows see the road 1.8 deg below the horizon (46 m away), 19 deg
  // up 2.8 deg below it (29 m): far beyond the cap.
  EXPECT_FALSE(derive(cam, {0, -20, 0}, 1.4, {}, &why));
  const auto roi = derive(cam, {0, -19, 0}, 1.4, {}, &why);
  ASSERT_TRUE(roi) << why;
  EXPECT_DOUBLE_EQ(roi->max_range_m, RoadRoiRule{}.max_range_m);
  EXPECT_FALSE(derive(cam, {0, 5, 0}, 0.0, {}, &why));
  EXPECT_EQ(why, "bad_prior");
}

// GIVEN rules with a bad field WHEN validated THEN invalid, naming the field
TEST(RoadRoi, RuleValidation) {
  std::string why;
  EXPECT_TRUE(RoadRoiRule{}.isValid(&why)) << why;
  RoadRoiRule r;
  r.max_resolution_ratio = 1.0;
  EXPECT_FALSE(r.isValid(&why));
  EXPECT_NE(why.find("max_resolution_ratio"), std::string::npos);
  r = RoadRoiRule{};
  r.edge_margin_frac = 0.5;
  EXPECT_FALSE(r.isValid(&why));
  EXPECT_NE(why.find("edge_margin_frac"), std::string::npos);
}

}  // namespace
}  // namespace vcalib
