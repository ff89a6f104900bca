// DriveSimulator: truth, ray-cast rendering of the road scene, road homographies, sensor samples.
#include "drivers/sim/simulator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "drivers/sim/motion_profile.h"
#include "drivers/sim/random.h"
#include "drivers/sim/road_shape.h"
#include "drivers/sim/texture.h"
#include "vcalib/drivers/log.h"

namespace vcalib::sim {
namespace {

constexpr char kLog[] = "sim";

// Road surface: asphalt tile (grain, specks, cracks) and a coarse blotch tile.
constexpr int kRoadTileN = 1024;
constexpr float kRoadTexelM = 0.02f;
constexpr int kBlotchTileN = 256;
constexpr float kBlotchTexelM = 0.25f;
constexpr float kRoadGrey = 100.0f, kRoadGrainGain = 0.6f, kRoadBlotchGain = 0.45f;
constexpr float kFarM = 2000.0f;  // beyond: the road is its mean grey, walls are not hit

// Lane markings along world x: lateral centre (m) and dashed or solid.
struct LaneLine {
  float y_m;
  bool dashed;
};
constexpr std::array<LaneLine, 4> kLaneLines{
    {{-5.25f, false}, {-1.75f, true}, {1.75f, true}, {5.25f, false}}};
constexpr float kLineWidthM = 0.15f, kDashM = 3.0f, kDashPeriodM = 12.0f;
constexpr float kPaintGrey = 215.0f, kPaintGrainGain = 0.25f;

// Walls: vertical planes parallel to world x, made of panels (buildings) of random height.
constexpr float kWallLeftYM = 8.0f, kWallRightYM = -9.0f;
constexpr float kPanelM = 4.0f;
constexpr int kPanels = 1024;  // panel pattern period: kPanels * kPanelM
constexpr float kWallTexelM = 0.03f;
constexpr float kJointM = 0.08f, kJointGrey = 45.0f;

// Shadows: dark ellipses fixed in the vehicle frame (x, y centre, semi-axes, m).
struct Blob {
  float x, y, ax, ay;
};
constexpr std::array<Blob, 5> kShadows{{{7.0f, -0.8f, 2.2f, 1.3f},
                                        {3.0f, 3.2f, 1.6f, 1.0f},
                                        {-5.5f, 0.6f, 2.0f, 1.2f},
                                        {1.0f, -3.4f, 1.4f, 0.9f},
                                        {13.0f, 2.5f, 3.0f, 1.5f}}};
constexpr float kShadowDepth = 0.45f, kShadowSoftness = 0.15f;

// Tree shadows: up to kTreesPerCell soft ellipses per kTreeCellM of road, fixed in the world
// (lateral position relative to the road's centreline).
constexpr float kTreeCellM = 6.0f;
constexpr int kTreesPerCell = 2;
constexpr float kTreeShadowDepth = 0.5f, kTreeShadowSoftness = 0.4f;

// 4096 quantiles of the standard normal distribution, for fast seeded pixel noise.
const std::array<float, 4096>& gaussianTable() {
  static const std::array<float, 4096> table = [] {
    std::array<float, 4096> t{};
    for (size_t i = 0; i < t.size(); ++i) {
      const double p = (static_cast<double>(i) + 0.5) / static_cast<double>(t.size());
      double x = 0.0;  // Newton on Phi(x) = p
      for (int it = 0; it < 60; ++it) {
        const double phi = 0.5 * std::erfc(-x / std::sqrt(2.0));
        const double pdf = std::exp(-0.5 * x * x) / std::sqrt(2.0 * M_PI);
        const double step = (phi - p) / std::max(pdf, 1e-300);
        x -= std::clamp(step, -1.0, 1.0);
        if (std::abs(step) < 1e-12) break;
      }
      t[i] = static_cast<float>(x);
    }
    return t;
  }();
  return table;
}

// Piecewise-linear log2 (exact at powers of two), monotonic: good enough to choose mip levels.
inline float fastLog2(float x) {
  uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return static_cast<float>(bits) * (1.0f / 8388608.0f) - 127.0f;
}

inline int floorInt(float x) {
  const int i = static_cast<int>(x);
  return i - (static_cast<float>(i) > x);
}

// Fraction of a footprint [c - f/2, c + f/2] covered by the band [lo, hi].
inline float coverage(float c, float f, float lo, float hi) {
  const float a = std::max(c - 0.5f * f, lo), b = std::min(c + 0.5f * f, hi);
  return std::clamp((b - a) / f, 0.0f, 1.0f);
}

// Positive remainder of x / period.
inline float wrap(float x, float period) {
  return x - period * static_cast<float>(floorInt(x / period));
}

Eigen::Matrix3d rotZ(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix();
}

// Another vehicle in one frame: an axis-aligned box relative to the camera centre.
struct Box {
  float lo[3], hi[3];
  float grey;
  float umin, umax, vmin, vmax;  // bounding rectangle in normalised coordinates
};

// What a ray meets: surface kind (0 sky, 1 road, 2 wall, 3 vehicle, 4 road beyond kFarM),
// distance along the ray (in units of its direction d), and what shading needs.
struct Hit {
  int kind;
  float s, s_road;
  int side;       // wall: 0 left, 1 right
  float panel_x;  // wall: x along the wall pattern
  const Box* box;
  int axis;  // vehicle: face normal axis
  float dx, dy, dz, n2;
  float road_cos;  // curved road: -(d . road normal), for the footprint
  float road_lat;  // curved road: lateral position from the centreline
  float wall_z;    // wall: height of the hit above the road
  float wall_cos;  // curved walls: |d . wall normal|, for the footprint
};

// Newton steps after the quadratic first guess of a curved road's or wall's intersection. One
// step was too few for the walls of a winding road: their rendered position then moved with the
// camera's pose, which made the pair-motion yaw rate 7% large and ~50 ms late on the issue 11
// drive (docs/BENCHMARKS.md, "Where the biases are and are not"); 8 steps: scale 1.00, 8 ms.
constexpr int kNewtonSteps = 8;

// Smallest positive root of a s^2 + b s + c = 0 (a may be 0), or -1 when there is none.
inline float smallestPositiveRoot(float a, float b, float c) {
  if (std::abs(a) < 1e-12f) return b != 0.0f && -c / b > 0.0f ? -c / b : -1.0f;
  const float disc = b * b - 4.0f * a * c;
  if (disc < 0.0f) return -1.0f;
  const float q = -0.5f * (b + std::copysign(std::sqrt(disc), b));
  const float r1 = q / a, r2 = q != 0.0f ? c / q : -1.0f;
  const float lo = std::min(r1, r2), hi = std::max(r1, r2);
  return lo > 0.0f ? lo : (hi > 0.0f ? hi : -1.0f);
}

// A tree shadow: centre (x from the road table's origin, lateral from the centreline), semi-axes.
struct TreeShadow {
  float x, y, ax, ay;
};

// Same surface (no geometric edge between the two hits).
inline bool sameSurface(const Hit& a, const Hit& b) {
  if (a.kind != b.kind) return false;
  if (a.kind == 2)
    return a.side == b.side &&
           floorInt(a.panel_x * (1.0f / kPanelM)) == floorInt(b.panel_x * (1.0f / kPanelM));
  if (a.kind == 3) return a.box == b.box && a.axis == b.axis;
  return true;
}

// The seeded road texture tiles, shared by the simulators of the same seed in a process (the
// tiles of the last few seeds are kept: tests and benchmarks create many simulators).
struct SceneTextures {
  MipTexture road, blotch;
};

std::shared_ptr<const SceneTextures> sceneTextures(uint64_t seed) {
  static std::mutex mutex;
  static std::map<uint64_t, std::shared_ptr<const SceneTextures>> cache;
  constexpr size_t kMaxSeeds = 8;
  const std::lock_guard<std::mutex> lock(mutex);
  if (auto it = cache.find(seed); it != cache.end()) return it->second;
  if (cache.size() >= kMaxSeeds) cache.clear();
  auto t = std::make_shared<SceneTextures>();
  t->road = MipTexture(asphaltTile(kRoadTileN, streamSeed(seed, 10, 0)), kRoadTileN);
  t->blotch = MipTexture(blotchTile(kBlotchTileN, streamSeed(seed, 11, 0)), kBlotchTileN);
  cache[seed] = t;
  return t;
}

}  // namespace

struct DriveSimulator::Impl {
  explicit Impl(const Scenario& s) : scenario(s) {}

  /// World -> camera rotation and camera centre at time t_s.
  void pose(double t_s, Eigen::Matrix3d* R_WtoC, Eigen::Vector3d* C_W, FrameTruth* truth) const;
  FrameTruth truthAtNs(int64_t t_ns) const;
  /// kRealRoad: the curved-road and tree-shadow code is compiled in (a separate instance keeps
  /// the plane straight road as fast as before).
  template <bool kRealRoad>
  void renderInto(double t_s, uint64_t index, cv::Mat* out) const;
  bool real_road = false;  // any of road_vertical_curvature_1_m, road_follows_path, tree_shadows

  Scenario scenario;
  bool valid = false;
  int64_t frames = 0;
  std::unique_ptr<MotionProfile> profile;
  std::shared_ptr<const SceneTextures> textures;
  int sw = 0, sh = 0;              // supersampled grid size
  std::vector<float> rays;         // (u, v) undistorted normalised coordinates per sub-sample
  std::vector<float> centre_rays;  // the same per pixel centre
  std::vector<float> corner_rays;  // the same per pixel corner ((W + 1) x (H + 1))
  float alpha2 = 0.0f;             // squared angular size of a sub-sample
  std::array<std::array<float, kPanels>, 2> panel_height{}, panel_grey{};
  std::unique_ptr<RoadShape> road;
  std::vector<std::array<TreeShadow, kTreesPerCell>> trees;  // per kTreeCellM from the origin
  std::vector<int> tree_count;
};

DriveSimulator::DriveSimulator(const Scenario& scenario) : impl_(std::make_unique<Impl>(scenario)) {
  Impl& m = *impl_;
  std::string why;
  if (!scenario.isValid(&why)) {
    VCALIB_LOG_ERROR(kLog, "invalid scenario: %s (no frames)", why.c_str());
    return;
  }
  m.valid = true;
  m.profile = std::make_unique<MotionProfile>(scenario);
  m.frames = static_cast<int64_t>(std::floor(m.profile->durationS() * scenario.fps + 1e-9));
  m.textures = sceneTextures(scenario.seed);
  Rng rng(streamSeed(scenario.seed, 12, 0));
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < kPanels; ++i) {
      const bool gap = rng.uniform() < 0.08;
      m.panel_height[side][i] = gap ? 0.0f : static_cast<float>(rng.uniform(2.5, 7.0));
      m.panel_grey[side][i] = static_cast<float>(rng.uniform(70.0, 170.0));
    }
  m.road = std::make_unique<RoadShape>(scenario, *m.profile, kFarM + 100.0);
  m.real_road = m.road->curvedHeight() || m.road->curvedPlan() || scenario.tree_shadows;
  if (scenario.tree_shadows) {
    Rng trees(streamSeed(scenario.seed, 13, 0));
    const size_t cells = static_cast<size_t>(m.road->lengthM() / kTreeCellM) + 1;
    m.trees.resize(cells);
    m.tree_count.resize(cells);
    for (size_t c = 0; c < cells; ++c) {
      for (int k = 0; k < kTreesPerCell; ++k) {
        if (trees.uniform() < 0.35) continue;  // a gap between the trees
        TreeShadow t;
        t.x = static_cast<float>((static_cast<double>(c) + trees.uniform()) * kTreeCellM);
        t.y = static_cast<float>(trees.uniform(-7.0, 7.0));
        t.ax = static_cast<float>(trees.uniform(1.2, 3.5));
        t.ay = static_cast<float>(trees.uniform(1.0, 2.8));
        m.trees[c][static_cast<size_t>(m.tree_count[c]++)] = t;
      }
    }
  }

  const CameraModel& cam = scenario.camera;
  const int ss = scenario.supersampling;
  m.sw = cam.width * ss;
  m.sh = cam.height * ss;
  // Rays of the pixel corners and centres: camera.normalize() of each; the sub-samples' rays
  // are interpolated bilinearly between the corners (the undistortion map is smooth: the error
  // is far below 0.01 pixel), which keeps the set-up fast for distorted cameras.
  m.corner_rays.resize(static_cast<size_t>(cam.width + 1) * (cam.height + 1) * 2);
  for (int r = 0; r <= cam.height; ++r)
    for (int c = 0; c <= cam.width; ++c) {
      const Eigen::Vector2d n = cam.normalize(Eigen::Vector2d(c - 0.5, r - 0.5));
      const size_t i = (static_cast<size_t>(r) * (cam.width + 1) + c) * 2;
      m.corner_rays[i] = static_cast<float>(n.x());
      m.corner_rays[i + 1] = static_cast<float>(n.y());
    }
  m.centre_rays.resize(static_cast<size_t>(cam.width) * cam.height * 2);
  for (int r = 0; r < cam.height; ++r)
    for (int c = 0; c < cam.width; ++c) {
      const Eigen::Vector2d n = cam.normalize(Eigen::Vector2d(c, r));
      const size_t i = (static_cast<size_t>(r) * cam.width + c) * 2;
      m.centre_rays[i] = static_cast<float>(n.x());
      m.centre_rays[i + 1] = static_cast<float>(n.y());
    }
  m.rays.resize(static_cast<size_t>(m.sw) * m.sh * 2);
  for (int r = 0; r < m.sh; ++r)
    for (int c = 0; c < m.sw; ++c) {
      // Sub-sample centres inside pixel (c / ss, r / ss), as fractions of the pixel from its
      // top-left corner.
      const int pc = c / ss, pr = r / ss;
      const double fx = (c % ss + 0.5) / ss, fy = (r % ss + 0.5) / ss;
      const size_t i = (static_cast<size_t>(r) * m.sw + c) * 2;
      for (int k = 0; k < 2; ++k) {
        auto corner = [&](int dc, int dr) {
          return static_cast<double>(
              m.corner_rays[(static_cast<size_t>(pr + dr) * (cam.width + 1) + pc + dc) * 2 + k]);
        };
        const double top = corner(0, 0) + fx * (corner(1, 0) - corner(0, 0));
        const double bottom = corner(0, 1) + fx * (corner(1, 1) - corner(0, 1));
        m.rays[i + k] = static_cast<float>(top + fy * (bottom - top));
      }
    }
  const double alpha = 2.0 / ((cam.fx + cam.fy) * ss);
  m.alpha2 = static_cast<float>(alpha * alpha);
}

DriveSimulator::~DriveSimulator() = default;

const Scenario& DriveSimulator::scenario() const {
  return impl_->scenario;
}
bool DriveSimulator::valid() const {
  return impl_->valid;
}
int64_t DriveSimulator::frameCount() const {
  return impl_->frames;
}
double DriveSimulator::durationS() const {
  return impl_->valid ? impl_->profile->durationS() : 0.0;
}

void DriveSimulator::Impl::pose(double t_s, Eigen::Matrix3d* R_WtoC, Eigen::Vector3d* C_W,
                                FrameTruth* truth) const {
  const VehicleState v = profile->at(t_s);
  MountingAngles a = scenario.mounting.angles;
  if (scenario.mount_step_time_s >= 0 && t_s >= scenario.mount_step_time_s) {
    a.yaw_deg += scenario.mount_step_delta.yaw_deg;
    a.pitch_deg += scenario.mount_step_delta.pitch_deg;
    a.roll_deg += scenario.mount_step_delta.roll_deg;
  }
  const Eigen::Matrix3d R_VtoC = rotationFromMounting(a);
  // Body -> road-aligned frame; the body rotates about the camera centre.
  const Eigen::Matrix3d R_BodyToRoad =
      (Eigen::AngleAxisd(v.body_pitch_rad, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(v.body_roll_rad, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const Eigen::Matrix3d R_RoadToC = R_VtoC * R_BodyToRoad.transpose();
  // The road frame below the vehicle: heading about world z, tilted onto the road's tangent
  // plane when the road is not flat (forward along the heading, up along the normal).
  Eigen::Matrix3d R_RoadToW = rotZ(v.heading_rad);
  const double h = scenario.mounting.height_m;
  double ground_z = 0.0, g1 = 0.0;
  if (road->curvedHeight()) {
    ground_z = road->height(v.x_m);
    g1 = road->slope(v.x_m);
    const double c = std::cos(v.heading_rad), sn = std::sin(v.heading_rad);
    const Eigen::Vector3d forward = Eigen::Vector3d(c, sn, g1 * c).normalized();
    const Eigen::Vector3d up = Eigen::Vector3d(-g1, 0.0, 1.0).normalized();
    R_RoadToW << forward, up.cross(forward), up;
  }
  *R_WtoC = R_RoadToC * R_RoadToW.transpose();
  *C_W = Eigen::Vector3d(v.x_m, v.y_m, ground_z) + h * R_RoadToW.col(2);
  if (truth) {
    truth->R_VtoC = R_VtoC;
    truth->mount = a;
    truth->R_RoadToC = R_RoadToC;
    truth->height_m = h;
    truth->speed_m_s = v.speed_m_s;
    truth->yaw_rate_rad_s = v.yaw_rate_rad_s;
    truth->accel_m_s2 = v.accel_m_s2;
    truth->position_W = Eigen::Vector3d(v.x_m, v.y_m, ground_z);
    truth->heading_rad = v.heading_rad;
    truth->R_WtoC = *R_WtoC;
    truth->C_W = *C_W;
    truth->R_VtoW = R_RoadToW * R_BodyToRoad;
    truth->body_pitch_rad = v.body_pitch_rad;
    truth->body_roll_rad = v.body_roll_rad;
    truth->road_pitch_rad = -std::atan(g1 * std::cos(v.heading_rad));
    // C = O + h n(x): dC/dt = dO/dt + h (dn/dx) vx, dn/dx = g'' (-1, 0, -g') / (1 + g'^2)^1.5.
    const double vx = v.vx_m_s, g2 = road->curvature(v.x_m);
    const double k = h * g2 * vx / std::pow(1.0 + g1 * g1, 1.5);
    const Eigen::Vector3d vel_W(vx - k, v.vy_m_s, g1 * vx - k * g1);
    truth->velocity_C_m_s = *R_WtoC * vel_W;
    truth->lever_arm_x_m = scenario.lever_arm_x_m;
    truth->can_time_offset_s = scenario.can_time_offset_s;
  }
}

FrameTruth DriveSimulator::Impl::truthAtNs(int64_t t_ns) const {
  FrameTruth t;
  if (!valid) return t;
  t.t_ns = t_ns;
  Eigen::Matrix3d R;
  Eigen::Vector3d C;
  pose(static_cast<double>(t_ns) * 1e-9, &R, &C, &t);
  return t;
}

FrameTruth DriveSimulator::truth(int64_t index) const {
  return impl_->truthAtNs(std::llround(static_cast<double>(index) * 1e9 / impl_->scenario.fps));
}

FrameTruth DriveSimulator::truthAt(double t_s) const {
  return impl_->truthAtNs(std::llround(t_s * 1e9));
}

PairTruth DriveSimulator::pairTruth(int64_t a, int64_t b) const {
  PairTruth p;
  if (!impl_->valid) return p;
  const FrameTruth ta = truth(a), tb = truth(b);
  p.t0_ns = ta.t_ns;
  p.t1_ns = tb.t_ns;
  p.R_AtoB = tb.R_WtoC * ta.R_WtoC.transpose();
  p.t_B = -tb.R_WtoC * (tb.C_W - ta.C_W);
  p.baseline_m = (tb.C_W - ta.C_W).norm();
  const FrameTruth mid = truthAt(0.5 * static_cast<double>(ta.t_ns + tb.t_ns) * 1e-9);
  if (mid.velocity_C_m_s.norm() > 0.0) p.t_c_mid = -mid.velocity_C_m_s.normalized();
  const double dt_s = static_cast<double>(tb.t_ns - ta.t_ns) * 1e-9;
  if (dt_s != 0.0) {
    const Eigen::AngleAxisd r(ta.R_VtoW.transpose() * tb.R_VtoW);
    p.rate_V_rad_s = r.axis() * r.angle() / dt_s;
  }
  return p;
}

double DriveSimulator::roadHeightM(double x_m) const {
  return impl_->valid ? impl_->road->height(x_m) : 0.0;
}

Frame DriveSimulator::render(int64_t index) const {
  Frame f;
  if (!impl_->valid || index < 0 || index >= impl_->frames) return f;
  f.t_ns = std::llround(static_cast<double>(index) * 1e9 / impl_->scenario.fps);
  f.sequence = static_cast<uint64_t>(index);
  const double t_s = static_cast<double>(f.t_ns) * 1e-9;
  if (impl_->real_road)
    impl_->renderInto<true>(t_s, static_cast<uint64_t>(index), &f.gray);
  else
    impl_->renderInto<false>(t_s, static_cast<uint64_t>(index), &f.gray);
  return f;
}

template <bool kRealRoad>
void DriveSimulator::Impl::renderInto(double t_s, uint64_t index, cv::Mat* out) const {
  const Scenario& sc = scenario;
  const MipTexture& road = textures->road;
  const MipTexture& blotch = textures->blotch;
  Eigen::Matrix3d R_WtoC;
  Eigen::Vector3d C;
  pose(t_s, &R_WtoC, &C, nullptr);
  const Eigen::Matrix3f R_CtoW = R_WtoC.transpose().cast<float>();
  // World ray of a sub-sample (u, v, 1): d = u * a + v * b + c.
  const float ax = R_CtoW(0, 0), ay = R_CtoW(1, 0), az = R_CtoW(2, 0);
  const float bx = R_CtoW(0, 1), by = R_CtoW(1, 1), bz = R_CtoW(2, 1);
  const float cx = R_CtoW(0, 2), cy = R_CtoW(1, 2), cz = R_CtoW(2, 2);
  const float h = static_cast<float>(C.z());
  const float cam_y = static_cast<float>(C.y());
  // Texture offsets: the camera position modulo each pattern's period (keeps floats small).
  const double road_period = kRoadTileN * static_cast<double>(kRoadTexelM);
  const float road_u0 = static_cast<float>(std::fmod(C.y(), road_period));
  const float road_v0 = static_cast<float>(std::fmod(C.x(), road_period));
  const double blotch_period = kBlotchTileN * static_cast<double>(kBlotchTexelM);
  const float blotch_u0 = static_cast<float>(std::fmod(C.y(), blotch_period));
  const float blotch_v0 = static_cast<float>(std::fmod(C.x(), blotch_period));
  const float dash_x0 = static_cast<float>(std::fmod(C.x(), static_cast<double>(kDashPeriodM)));
  const double wall_period = kPanels * static_cast<double>(kPanelM);
  const float wall_x0 = static_cast<float>(std::fmod(C.x(), wall_period));
  const float wall_u0 =
      static_cast<float>(std::fmod(C.x(), road_period * kWallTexelM / kRoadTexelM));
  const float inv_road_texel = 1.0f / kRoadTexelM, inv_blotch_texel = 1.0f / kBlotchTexelM;
  const float log2_road_texel = std::log2(kRoadTexelM), log2_wall_texel = std::log2(kWallTexelM);
  const float blotch_level_shift = std::log2(kBlotchTexelM / kRoadTexelM);
  const float wall_rel[2] = {kWallLeftYM - cam_y, kWallRightYM - cam_y};
  const bool between_walls = wall_rel[0] > 0.0f && wall_rel[1] < 0.0f;
  const float cos_h = static_cast<float>(std::cos(profile->at(t_s).heading_rad));
  const float sin_h = static_cast<float>(std::sin(profile->at(t_s).heading_rad));
  // Curved road (height and/or plan): the local quadratic of the height and of the centreline at
  // the camera's x gives the first guess of each intersection, Newton steps on the tables
  // (RoadShape) refine it. All lengths relative to the camera centre; x in table steps.
  const RoadShape& rs = *this->road;
  const bool curved_height = kRealRoad && rs.curvedHeight();
  const bool curved_plan = kRealRoad && rs.curvedPlan();
  const float inv_step = static_cast<float>(1.0 / RoadShape::kStepM);
  const float i0 = static_cast<float>(rs.index(C.x()));
  const float cam_z = static_cast<float>(C.z());
  const float g0 = rs.heightAt(i0), g1 = static_cast<float>(rs.slope(C.x()));
  const float g2 = static_cast<float>(rs.curvature(C.x()));
  constexpr float kCentreDiffM = 4.0f;
  const float c_minus = rs.centreAt(i0 - kCentreDiffM * inv_step);
  const float c0 = rs.centreAt(i0), c_plus = rs.centreAt(i0 + kCentreDiffM * inv_step);
  const float c1 = (c_plus - c_minus) / (2.0f * kCentreDiffM);
  const float c2 = (c_plus - 2.0f * c0 + c_minus) / (kCentreDiffM * kCentreDiffM);
  const float wall_offset[2] = {kWallLeftYM, kWallRightYM};
  const float cam_lat = cam_y - c0;  // the camera's lateral position on a curved road
  const float kappa_8 = static_cast<float>(rs.maxCentreCurvature() / 8.0);
  const bool trees = kRealRoad && !this->trees.empty();

  // Other vehicles of this frame.
  std::vector<Box> boxes;
  const VehicleState vs = profile->at(t_s);
  for (const OtherVehicle& ov : sc.other_vehicles) {
    const double xc = ov.start_x_m + vs.distance_m + ov.relative_speed_m_s * t_s;
    Box b;
    const double lo[3] = {xc - 0.5 * ov.length_m, ov.lateral_y_m - 0.5 * ov.width_m, 0.0};
    const double hi[3] = {xc + 0.5 * ov.length_m, ov.lateral_y_m + 0.5 * ov.width_m, ov.height_m};
    for (int k = 0; k < 3; ++k) {
      b.lo[k] = static_cast<float>(lo[k] - C[k]);
      b.hi[k] = static_cast<float>(hi[k] - C[k]);
    }
    b.grey = ov.grey;
    b.umin = b.vmin = 1e30f;
    b.umax = b.vmax = -1e30f;
    int in_front = 0;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p_W((corner & 1) ? hi[0] : lo[0], (corner & 2) ? hi[1] : lo[1],
                                (corner & 4) ? hi[2] : lo[2]);
      const Eigen::Vector3d p_C = R_WtoC * (p_W - C);
      if (p_C.z() <= 0.05) continue;
      ++in_front;
      b.umin = std::min(b.umin, static_cast<float>(p_C.x() / p_C.z()));
      b.umax = std::max(b.umax, static_cast<float>(p_C.x() / p_C.z()));
      b.vmin = std::min(b.vmin, static_cast<float>(p_C.y() / p_C.z()));
      b.vmax = std::max(b.vmax, static_cast<float>(p_C.y() / p_C.z()));
    }
    if (in_front == 0) continue;
    if (in_front < 8) b.umin = b.vmin = -1e30f, b.umax = b.vmax = 1e30f;  // straddles the camera
    boxes.push_back(b);
  }

  const int W = sc.camera.width, H = sc.camera.height, ss = sc.supersampling;
  out->create(H, W, CV_8UC1);
  const float inv_n = 1.0f / static_cast<float>(ss * ss);
  const std::array<float, 4096>& gauss = gaussianTable();
  const float sigma = static_cast<float>(sc.pixel_noise_sigma);
  Rng noise(streamSeed(sc.seed, 2, index));
  const bool walls = sc.walls, shadows = sc.shadows;

  // The surface met by the ray of normalised coordinates (u, v).
  auto intersect = [&](float u, float v, Hit* hit) {
    const float dx = ax * u + bx * v + cx, dy = ay * u + by * v + cy, dz = az * u + bz * v + cz;
    const float n2 = u * u + v * v + 1.0f;
    float best = kFarM;
    int kind = 0;  // 0 sky, 1 road, 2 wall, 3 vehicle
    float s_road = 0.0f, road_cos = -dz;
    if (curved_height) {
      // cam_z + s dz = height(x + s dx): quadratic model, then Newton on the table.
      float s = smallestPositiveRoot(-0.5f * g2 * dx * dx, dz - g1 * dx, cam_z - g0);
      for (int it = 0; it < kNewtonSteps && s > 0.0f; ++it) {
        float slope;
        const float f = cam_z + s * dz - rs.heightAt(i0 + s * dx * inv_step, &slope);
        road_cos = -(dz - slope * inv_step * dx);
        if (!(road_cos > 0.0f)) break;
        s = std::clamp(s + f / road_cos, 0.5f * s, 2.0f * s);
      }
      if (s > 0.0f && s * s * n2 < kFarM * kFarM && road_cos > 0.0f) {
        s_road = best = s;
        kind = 1;
      } else if (dz < 0.0f) {
        kind = 4;  // road beyond kFarM (or beyond a crest): its mean
      }
    } else if (dz < 0.0f) {
      s_road = -h / dz;
      if (s_road * s_road * n2 < kFarM * kFarM) {
        best = s_road;
        kind = 1;
      } else {
        kind = 4;  // road beyond kFarM: its mean
      }
    }
    int wall_side = 0;
    float wall_panel_x = 0.0f, wall_z = 0.0f, wall_cos = 0.0f;
    // Between straight walls, a ray that meets the road between them meets no wall first. On a
    // curved road the same holds when the ground segment from the camera to the road point stays
    // between the walls: the centreline is at most kappa L^2 / 8 from the segment's chord.
    bool road_before_walls = kind == 1 && between_walls && !curved_plan &&
                             s_road * dy < wall_rel[0] && s_road * dy > wall_rel[1];
    float lat = 0.0f;  // curved road: the road point's lateral position from the centreline
    if (kind == 1 && curved_plan)
      lat = cam_y + s_road * dy - rs.centreAt(i0 + s_road * dx * inv_step);
    if (kind == 1 && curved_plan && walls) {
      const float margin = kappa_8 * s_road * s_road * (dx * dx + dy * dy);
      road_before_walls = std::max(lat, cam_lat) + margin < kWallLeftYM &&
                          std::min(lat, cam_lat) - margin > kWallRightYM;
    }
    if (walls && (dy != 0.0f || curved_plan) && !road_before_walls) {
      const float inv_dy = 1.0f / dy;
      for (int side = 0; side < 2; ++side) {
        float s = wall_rel[side] * inv_dy, w_cos = 0.0f;
        if (curved_plan) {
          // cam_y + s dy = centre(x + s dx) + offset: quadratic model, then Newton.
          s = smallestPositiveRoot(-0.5f * c2 * dx * dx, dy - c1 * dx,
                                   cam_y - c0 - wall_offset[side]);
          for (int it = 0; it < kNewtonSteps && s > 0.0f; ++it) {
            float slope;
            const float f =
                cam_y + s * dy - rs.centreAt(i0 + s * dx * inv_step, &slope) - wall_offset[side];
            w_cos = dy - slope * inv_step * dx;
            if (std::abs(w_cos) < 1e-6f) break;
            s = std::clamp(s - f / w_cos, 0.5f * s, 2.0f * s);
          }
        }
        if (!(s > 0.0f) || s >= best || s * s * n2 > kFarM * kFarM) continue;
        const float z =
            curved_height ? cam_z + s * dz - rs.heightAt(i0 + s * dx * inv_step) : h + s * dz;
        const float px = wall_x0 + s * dx;
        const int panel = floorInt(px * (1.0f / kPanelM)) & (kPanels - 1);
        if (z >= 0.0f && z < panel_height[side][static_cast<size_t>(panel)]) {
          best = s;
          kind = 2;
          wall_side = side;
          wall_panel_x = px;
          wall_z = z;
          wall_cos = std::abs(w_cos);
        }
      }
    }
    const Box* hit_box = nullptr;
    int hit_axis = 0;
    for (const Box& b : boxes) {
      if (u < b.umin || u > b.umax || v < b.vmin || v > b.vmax) continue;
      const float d[3] = {dx, dy, dz};
      float tmin = 0.0f, tmax = best;
      int axis = -1;
      for (int k = 0; k < 3; ++k) {
        const float inv = 1.0f / d[k];
        float t0 = b.lo[k] * inv, t1 = b.hi[k] * inv;
        if (t0 > t1) std::swap(t0, t1);
        if (t0 > tmin) tmin = t0, axis = k;
        tmax = std::min(tmax, t1);
      }
      if (axis >= 0 && tmin <= tmax && tmin < best) {
        best = tmin;
        kind = 3;
        hit_box = &b;
        hit_axis = axis;
      }
    }
    *hit = Hit{kind, best, s_road, wall_side, wall_panel_x, hit_box, hit_axis, dx,
               dy,   dz,   n2,     road_cos,  lat,          wall_z,  wall_cos};
  };

  // Grey of the surface hit, filtered over a footprint of angular size sqrt(a2).
  auto shadeHit = [&](const Hit& hit, float a2) -> float {
    const float dx = hit.dx, dy = hit.dy, dz = hit.dz, n2 = hit.n2, s_road = hit.s_road;
    const float best = hit.s;
    const float wall_panel_x = hit.panel_x;
    const int wall_side = hit.side, hit_axis = hit.axis;
    const Box* hit_box = hit.box;
    const float h2a2 = h * h * a2;
    switch (hit.kind) {
      case 1: {
        const float lx = s_road * dx, ly = s_road * dy;
        const float inv_dz = 1.0f / -dz;
        const float f2 = curved_height  // footprint, m^2
                             ? s_road * s_road * a2 * n2 * std::sqrt(n2) / hit.road_cos
                             : h2a2 * n2 * std::sqrt(n2) * inv_dz * inv_dz * inv_dz;
        const float level = 0.5f * fastLog2(f2) - log2_road_texel;
        const float fine =
            road.sample((road_u0 + ly) * inv_road_texel, (road_v0 + lx) * inv_road_texel, level);
        const float coarse =
            blotch.sample((blotch_u0 + ly) * inv_blotch_texel, (blotch_v0 + lx) * inv_blotch_texel,
                          level - blotch_level_shift);
        float g =
            kRoadGrey + kRoadGrainGain * (fine - 128.0f) + kRoadBlotchGain * (coarse - 128.0f);
        const float fm = std::max(std::sqrt(f2), 1e-3f);
        const float ix = i0 + lx * inv_step;  // table index of the hit
        // Lateral position: world y, or from the centreline on a curved road.
        const float wy = curved_plan ? hit.road_lat : cam_y + ly;
        for (const LaneLine& line : kLaneLines) {
          if (std::abs(wy - line.y_m) > 0.5f * (kLineWidthM + fm)) continue;
          float cov =
              coverage(wy, fm, line.y_m - 0.5f * kLineWidthM, line.y_m + 0.5f * kLineWidthM);
          if (line.dashed) {
            const float xd = wrap(dash_x0 + lx, kDashPeriodM);
            cov *= coverage(xd, fm, 0.0f, kDashM) +
                   coverage(xd, fm, kDashPeriodM, kDashPeriodM + kDashM);
          }
          const float paint = kPaintGrey + kPaintGrainGain * (fine - 128.0f);
          g += cov * (paint - g);
        }
        if (shadows) {
          const float vx = cos_h * lx + sin_h * ly, vy = -sin_h * lx + cos_h * ly;
          for (const Blob& bl : kShadows) {
            const float ex = (vx - bl.x) / bl.ax, ey = (vy - bl.y) / bl.ay;
            const float q = ex * ex + ey * ey;
            if (q > 1.5f) continue;
            const float inside =
                std::clamp((1.0f - std::sqrt(q)) / kShadowSoftness + 0.5f, 0.0f, 1.0f);
            g *= 1.0f - kShadowDepth * inside;
          }
        }
        if (trees) {
          const float xm = ix * static_cast<float>(RoadShape::kStepM);
          const int cell = floorInt(xm * (1.0f / kTreeCellM));
          for (int c = std::max(0, cell - 1);
               c <= cell + 1 && c < static_cast<int>(tree_count.size()); ++c)
            for (int k = 0; k < tree_count[static_cast<size_t>(c)]; ++k) {
              const TreeShadow& t = this->trees[static_cast<size_t>(c)][static_cast<size_t>(k)];
              const float ex = (xm - t.x) / t.ax, ey = (wy - t.y) / t.ay;
              const float q = ex * ex + ey * ey;
              if (q > 2.0f) continue;
              const float inside =
                  std::clamp((1.0f - std::sqrt(q)) / kTreeShadowSoftness + 0.5f, 0.0f, 1.0f);
              g *= 1.0f - kTreeShadowDepth * inside;
            }
        }
        return g;
      }
      case 2: {
        const float s = best;
        const float z = hit.wall_z;
        const float rel = wall_rel[wall_side];
        const float ady = std::abs(dy);
        const float f2 = curved_plan
                             ? s * s * a2 * n2 * std::sqrt(n2) / std::max(hit.wall_cos, 1e-6f)
                             : rel * rel * a2 * n2 * std::sqrt(n2) / (ady * ady * ady);
        const float level = 0.5f * fastLog2(f2) - log2_wall_texel;
        const float fine =
            road.sample((wall_u0 + s * dx) * (1.0f / kWallTexelM), z * (1.0f / kWallTexelM), level);
        const int panel = floorInt(wall_panel_x * (1.0f / kPanelM)) & (kPanels - 1);
        float g = panel_grey[wall_side][static_cast<size_t>(panel)] + 0.5f * (fine - 128.0f);
        const float fm = std::max(std::sqrt(f2), 1e-3f);
        const float xp =
            wall_panel_x - kPanelM * static_cast<float>(floorInt(wall_panel_x * (1.0f / kPanelM)));
        const float joint = std::max(coverage(xp, fm, 0.0f, 0.5f * kJointM),
                                     coverage(xp, fm, kPanelM - 0.5f * kJointM, kPanelM));
        const float zb = wrap(z, 1.5f);  // horizontal joints every 1.5 m
        const float joint_h =
            coverage(zb, fm, 0.0f, 0.5f * kJointM) + coverage(zb, fm, 1.5f - 0.5f * kJointM, 1.5f);
        return g + std::min(1.0f, joint + joint_h) * (kJointGrey - g);
      }
      case 3: {
        const float t = best;
        const float p[3] = {t * dx, t * dy, h + t * dz};  // relative x, y; absolute z
        const float height = hit_box->hi[2] + h;
        float g = hit_box->grey;
        if (hit_axis == 2) return std::min(255.0f, g * 1.25f);  // roof
        if (hit_axis == 1) g *= 0.8f;                           // side
        const int along = hit_axis == 0 ? 1 : 0;
        const float inset = 0.3f;
        const bool in_window = p[2] > 0.55f * height && p[2] < 0.85f * height &&
                               p[along] > hit_box->lo[along] + inset &&
                               p[along] < hit_box->hi[along] - inset;
        if (in_window) return g * 0.35f;
        if (p[2] < 0.35f) return g * 0.45f;  // wheels and bumper shadow
        return g;
      }
      case 4:
        return kRoadGrey;
      default: {
        const float e = dz / std::sqrt(n2);  // elevation sine
        return 175.0f + 50.0f * std::min(1.0f, 3.0f * e);
      }
    }
  };

  // Adaptive supersampling: when the four corners and the centre of a pixel meet the same
  // surface, the pixel is shaded once at its centre with the footprint of the whole pixel
  // (mip-mapped textures and box-filtered markings filter it); at surface edges its ss x ss
  // sub-samples are shaded and averaged.
  std::vector<Hit> corners_top(static_cast<size_t>(W + 1)), corners_bottom(corners_top.size());
  auto cornerRow = [&](int r, std::vector<Hit>* out_row) {
    const float* ray = &corner_rays[static_cast<size_t>(r) * (W + 1) * 2];
    for (int x = 0; x <= W; ++x, ray += 2) intersect(ray[0], ray[1], &(*out_row)[x]);
  };
  cornerRow(0, &corners_top);
  const float pixel_a2 = alpha2 * static_cast<float>(ss * ss);
  uint64_t bits = 0;
  int bits_left = 0;
  for (int y = 0; y < H; ++y) {
    uint8_t* row = out->ptr<uint8_t>(y);
    const float* centre = &centre_rays[static_cast<size_t>(y) * W * 2];
    cornerRow(y + 1, &corners_bottom);
    for (int x = 0; x < W; ++x, centre += 2) {
      Hit c;
      intersect(centre[0], centre[1], &c);
      const bool uniform = sameSurface(c, corners_top[x]) && sameSurface(c, corners_top[x + 1]) &&
                           sameSurface(c, corners_bottom[x]) &&
                           sameSurface(c, corners_bottom[x + 1]);
      float g = 0.0f;
      if (uniform) {
        g = shadeHit(c, pixel_a2);
      } else {
        for (int sy = 0; sy < ss; ++sy) {
          const float* ray = &rays[(static_cast<size_t>(y * ss + sy) * sw + x * ss) * 2];
          for (int sx = 0; sx < ss; ++sx, ray += 2) {
            Hit hs;
            intersect(ray[0], ray[1], &hs);
            g += shadeHit(hs, alpha2);
          }
        }
        g *= inv_n;
      }
      if (bits_left == 0) {
        bits = noise.next();
        bits_left = 4;
      }
      const float n = gauss[bits & 4095u];
      bits >>= 16;
      --bits_left;
      row[x] = static_cast<uint8_t>(std::clamp(g + sigma * n + 0.5f, 0.0f, 255.0f));
    }
    corners_top.swap(corners_bottom);
  }
}

Eigen::Matrix3d DriveSimulator::roadHomography(int64_t a, int64_t b) const {
  if (!impl_->valid) return Eigen::Matrix3d::Identity();
  const CameraModel& cam = impl_->scenario.camera;
  Eigen::Matrix3d K;
  K << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1;
  // G maps road points (X, Y, 1) in world coordinates to pixels: K [r1 r2 -R C].
  auto roadToPixel = [&](int64_t index) {
    Eigen::Matrix3d R;
    Eigen::Vector3d C;
    impl_->pose(static_cast<double>(truth(index).t_ns) * 1e-9, &R, &C, nullptr);
    Eigen::Matrix3d G;
    G.col(0) = R.col(0);
    G.col(1) = R.col(1);
    G.col(2) = -R * C;
    return Eigen::Matrix3d(K * G);
  };
  Eigen::Matrix3d Hab = roadToPixel(b) * roadToPixel(a).inverse();
  return Hab / Hab(2, 2);
}

std::vector<VehicleSample> DriveSimulator::vehicleSamples(int64_t t0_ns, int64_t t1_ns) const {
  std::vector<VehicleSample> out;
  if (!impl_->valid) return out;
  const Scenario& sc = impl_->scenario;
  const double period_ns = 1e9 / sc.can_rate_hz;
  // Stamps on the CAN clock: a sample stamped t describes the instant t - offset.
  const double offset_s = sc.can_time_offset_s;
  const int64_t end_ns = std::min(
      t1_ns, static_cast<int64_t>(std::floor((durationS() + std::max(0.0, offset_s)) * 1e9)) + 1);
  int64_t k = std::max<int64_t>(
      0, static_cast<int64_t>(std::ceil(static_cast<double>(t0_ns) / period_ns)) - 1);
  for (;; ++k) {
    const int64_t t_ns = std::llround(static_cast<double>(k) * period_ns);
    if (t_ns >= end_ns) break;
    if (t_ns < t0_ns) continue;
    const VehicleState v = impl_->profile->at(static_cast<double>(t_ns) * 1e-9 - offset_s);
    Rng rng(streamSeed(sc.seed, 3, static_cast<uint64_t>(k)));
    VehicleSample s;
    s.t_ns = t_ns;
    // Wheel-speed sensors read exactly zero at standstill.
    const double speed = v.speed_m_s * sc.odometer_scale + sc.speed_noise_m_s * rng.gaussian();
    s.speed_m_s = v.speed_m_s > 0.0 ? std::max(0.0, speed) : 0.0;
    s.yaw_rate_rad_s = v.yaw_rate_rad_s + sc.yaw_rate_noise_rad_s * rng.gaussian();
    s.has_speed = s.has_yaw_rate = true;
    out.push_back(s);
  }
  return out;
}

}  // namespace vcalib::sim
