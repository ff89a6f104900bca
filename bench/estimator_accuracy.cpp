// Accuracy evaluation: the required simulator scenarios through the vcalib estimator and the
// OpenCV baseline; prints errors, times to calibrated / recalibrating, 95% coverage, ms per pair.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <opencv2/core/utility.hpp>

#include "drivers/sim/simulator.h"
#include "vcalib/estimator/calibrator.h"
#include "vcalib/estimator/mounting.h"
#include "vcalib/estimator/road_roi.h"

namespace {

using vcalib::CalibrationStatus;
using vcalib::sim::Scenario;

constexpr double kDegToRad = M_PI / 180.0;

struct Case {
  std::string name;
  Scenario scenario;
  bool drift = false;  ///< report recalibration after the scenario's mount step
  double max_yaw_rate_rad_s = 1.0 * M_PI / 180.0;  ///< this program's yaw-rate gate
  bool gate_lateral_accel = true;  ///< false: the steady curves of the yaw-rate sweep
};

/// Driving gate of this program (the daemon has the real gates).
struct Gate {
  double min_speed_m_s = 5.0;
  double max_yaw_rate_rad_s = 1.0 * kDegToRad;  ///< the case's
  double max_accel_m_s2 = 1.0;
  double max_lateral_accel_m_s2 = 0.4;  ///< speed x yaw rate (the daemon's default gate)
};

/// Vehicle motion over [t0, t1) from the reported (noisy, scaled) vehicle samples; the
/// acceleration is the least-squares slope of the speed over the last 0.5 s.
vcalib::PairMotion motionOf(const vcalib::sim::DriveSimulator& sim, int64_t t0, int64_t t1) {
  vcalib::PairMotion m;
  const std::vector<vcalib::VehicleSample> s = sim.vehicleSamples(t0, t1);
  double speed = 0, yaw = 0;
  int n = 0, n_yaw = 0;
  for (const auto& v : s) {
    if (v.has_speed) {
      speed += v.speed_m_s;
      ++n;
    }
    if (v.has_yaw_rate) {
      yaw += v.yaw_rate_rad_s;
      ++n_yaw;
    }
  }
  if (n == 0) return m;
  m.speed_known = true;
  m.speed_m_s = speed / n;
  m.yaw_rate_known = n_yaw > 0;
  m.yaw_rate_rad_s = n_yaw > 0 ? yaw / n_yaw : 0.0;
  m.distance_m = m.speed_m_s * static_cast<double>(t1 - t0) * 1e-9;
  double st = 0, sv = 0, stt = 0, stv = 0;
  int k = 0;
  for (const auto& v : sim.vehicleSamples(std::max<int64_t>(0, t1 - 500'000'000), t1))
    if (v.has_speed) {
      const double t = static_cast<double>(v.t_ns - t1) * 1e-9;
      st += t;
      sv += v.speed_m_s;
      stt += t * t;
      stv += t * v.speed_m_s;
      ++k;
    }
  const double den = k * stt - st * st;
  if (k >= 3 && den > 0) m.accel_m_s2 = (k * stv - st * sv) / den;
  return m;
}

bool passes(const Gate& g, const vcalib::PairMotion& m) {
  return m.speed_known && m.speed_m_s >= g.min_speed_m_s &&
         std::abs(m.yaw_rate_rad_s) <= g.max_yaw_rate_rad_s &&
         std::abs(m.accel_m_s2) <= g.max_accel_m_s2 &&
         std::abs(m.speed_m_s * m.yaw_rate_rad_s) <= g.max_lateral_accel_m_s2;
}

struct Result {
  double rot_err_deg = NAN;
  double height_err_pct = NAN;
  std::optional<double> t_calibrated_s;  ///< first "calibrated"
  std::optional<double> t_ok_s;          ///< from then on calibrated and within 0.2 deg
  std::optional<double> t_recal_s;       ///< first "recalibrating" after the step, from the step
  std::optional<double> t_new_s;  ///< after the step: from then on within 0.2 deg of the new truth
  double ms_per_pair = NAN;       ///< median feed() time
  int pairs_fed = 0;
  std::string status;
};

/// How often the truth lies within the published 95% interval (1.96 sigma) per axis, and the
/// mean NEES, over the frames from the first "calibrated" on while the status is "calibrated".
struct Coverage {
  int64_t frames = 0;
  Eigen::Vector4i within = Eigen::Vector4i::Zero();  ///< yaw, pitch, roll, height
  int64_t height_frames = 0;
  double nees_sum = 0;
  int64_t nees_frames = 0;
  int nees_dof = 0;

  void add(const vcalib::Calibration& cal, const vcalib::sim::FrameTruth& truth) {
    if (cal.status != CalibrationStatus::kCalibrated || !cal.std_deg.allFinite()) return;
    const vcalib::MountingAngles& t = truth.mount;
    const Eigen::Vector3d e(std::remainder(cal.mount.yaw_deg - t.yaw_deg, 360.0),
                            cal.mount.pitch_deg - t.pitch_deg,
                            std::remainder(cal.mount.roll_deg - t.roll_deg, 360.0));
    ++frames;
    for (int k = 0; k < 3; ++k) within(k) += std::abs(e(k)) <= 1.96 * cal.std_deg(k);
    const bool height = cal.height_m && std::isfinite(cal.height_std_m);
    Eigen::Vector4d d;
    d << e, height ? *cal.height_m - truth.height_m : 0.0;
    if (height) {
      ++height_frames;
      within(3) += std::abs(d(3)) <= 1.96 * cal.height_std_m;
    }
    const int n = height ? 4 : 3;
    if (!cal.covariance.topLeftCorner(n, n).allFinite()) return;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(cal.covariance.topLeftCorner(n, n));
    if (ldlt.info() != Eigen::Success) return;
    const Eigen::VectorXd dn = d.head(n);
    nees_sum += dn.dot(ldlt.solve(dn));
    ++nees_frames;
    nees_dof = n;
  }
  void print(const std::string& name) const {
    if (frames == 0) {
      std::printf("|   %s coverage: no calibrated frame with an uncertainty\n", name.c_str());
      return;
    }
    auto pct = [](int64_t k, int64_t n) { return n > 0 ? 100.0 * k / n : NAN; };
    std::printf(
        "|   %s coverage over %lld calibrated frames: yaw %.1f%% pitch %.1f%% roll %.1f%% height "
        "%.1f%% within 95%%; NEES mean %.2f (%d dof)\n",
        name.c_str(), static_cast<long long>(frames), pct(within(0), frames),
        pct(within(1), frames), pct(within(2), frames), pct(within(3), height_frames),
        nees_frames > 0 ? nees_sum / nees_frames : NAN, nees_dof);
  }
};

/// --trace FILE: per frame, the first estimator's error against the truth and its 1-sigma
/// (scenario, t_s, status, yaw, pitch, roll error, their sigmas (deg), height error, sigma (m)).
FILE* g_trace = nullptr;

struct Runner {
  std::unique_ptr<vcalib::PairCalibrator> cal;
  Result r;
  std::vector<double> ms;
  std::optional<double> last_bad_s, last_bad_after_step_s;
  Coverage coverage;
};

void report(const char* scenario, const char* estimator, const Result& r) {
  auto opt = [](const std::optional<double>& v) {
    char b[32];
    if (v)
      std::snprintf(b, sizeof b, "%.1f", *v);
    else
      std::snprintf(b, sizeof b, "-");
    return std::string(b);
  };
  std::printf("| %-14s | %-10s | %8.3f | %7.2f | %6s | %6s | %6s | %6s | %7.2f | %5d | %-13s |\n",
              scenario, estimator, r.rot_err_deg, r.height_err_pct, opt(r.t_calibrated_s).c_str(),
              opt(r.t_ok_s).c_str(), opt(r.t_recal_s).c_str(), opt(r.t_new_s).c_str(),
              r.ms_per_pair, r.pairs_fed, r.status.c_str());
  std::fflush(stdout);
}

void run(const Case& c, bool with_baseline, const std::vector<std::string>& trackers,
         const std::vector<std::string>& rois, const vcalib::CalibratorOptions& base,
         const vcalib::BlockMatchOptions& bm, bool allow_curves, bool with_translation_only) {
  vcalib::sim::DriveSimulator sim(c.scenario);
  if (!sim.valid()) {
    std::printf("| %-14s | scenario invalid |\n", c.name.c_str());
    return;
  }
  vcalib::Mounting nominal = c.scenario.mounting;  // initial guess: 2 deg and 10% off
  nominal.angles.yaw_deg += 2.0;
  nominal.angles.pitch_deg += 2.0;
  nominal.angles.roll_deg += 2.0;
  nominal.height_m *= 1.1;
  vcalib::CalibratorOptions options = base;
  if (allow_curves) options.measurer.max_yaw_rate_rad_s = 0.1;  // 5.7 deg/s
  std::vector<Runner> runners;
  std::vector<std::string> names;
  {
    const vcalib::RectifyOptions& r = options.measurer.rectify;
    const auto roi =
        vcalib::deriveRoadRoi(c.scenario.camera, vcalib::rotationFromMounting(nominal.angles),
                              nominal.height_m, r.roi_rule, r.givenRoi(), nullptr);
    if (roi)
      std::printf("| %-14s | road ROI derived from the nominal: %.2f-%.2f m, |y| <= %.2f m\n",
                  c.name.c_str(), roi->min_range_m, roi->max_range_m, roi->max_lateral_m);
  }
  for (const std::string& t : trackers) {
    for (const std::string& roi : rois) {
      vcalib::CalibratorOptions o = options;
      o.measurer.tracker.method = t == "bm" ? vcalib::TrackerOptions::Method::kBlockMatching
                                            : vcalib::TrackerOptions::Method::kKlt;
      o.measurer.tracker.block_matching = bm;
      if (roi == "fixed") {  // the fixed road ROI used before it was derived
        o.measurer.rectify.roi_min_range_m = 1.0;
        o.measurer.rectify.roi_max_range_m = 8.0;
        o.measurer.rectify.roi_max_lateral_m = 4.0;
      }
      runners.push_back(
          {vcalib::makeCalibrator(c.scenario.camera, nominal, o), {}, {}, {}, {}, {}});
      names.push_back("vcalib" + (trackers.size() > 1 ? "-" + t : std::string()) +
                      (rois.size() > 1 ? "-" + roi : std::string()));
      if (with_translation_only) {  // the pure-translation model (Miksch et al. 2010) beside it
        o.measurer.motion.estimate_rotation = false;
        runners.push_back(
            {vcalib::makeCalibrator(c.scenario.camera, nominal, o), {}, {}, {}, {}, {}});
        names.push_back(names.back() + "-transl");
      }
    }
  }
  if (with_baseline)
    runners.push_back(
        {vcalib::makeOpenCvBaseline(c.scenario.camera, nominal, options), {}, {}, {}, {}, {}});
  if (with_baseline) names.push_back("opencv");
  Gate gate;
  gate.max_yaw_rate_rad_s = allow_curves ? 0.1 : c.max_yaw_rate_rad_s;
  if (!c.gate_lateral_accel) gate.max_lateral_accel_m_s2 = INFINITY;
  const double step_s = c.scenario.mount_step_time_s;
  vcalib::Frame prev = sim.render(0);
  for (int64_t i = 1; i < sim.frameCount(); ++i) {
    vcalib::Frame cur = sim.render(i);
    const vcalib::sim::FrameTruth truth = sim.truth(i);
    const double t_s = static_cast<double>(cur.t_ns) * 1e-9;
    const vcalib::PairMotion motion = motionOf(sim, prev.t_ns, cur.t_ns);
    const bool fed = passes(gate, motion);
    for (Runner& run : runners) {
      if (fed) {
        const auto t0 = std::chrono::steady_clock::now();
        run.cal->feed(prev, cur, motion);
        run.ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
        ++run.r.pairs_fed;
      }
      const vcalib::Calibration& cal = run.cal->calibration();
      const double err = vcalib::rotationAngleDeg(truth.R_VtoC, cal.R_VtoC);
      const bool calibrated = cal.status == CalibrationStatus::kCalibrated;
      if (calibrated && !run.r.t_calibrated_s) run.r.t_calibrated_s = t_s;
      if (!calibrated || err > 0.2) run.last_bad_s = t_s;
      run.coverage.add(cal, truth);
      if (g_trace && &run == &runners.front()) {
        const vcalib::MountingAngles& tm = truth.mount;
        std::fprintf(
            g_trace, "%s,%.3f,%s,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.5f,%.5f\n", c.name.c_str(), t_s,
            vcalib::toString(cal.status), std::remainder(cal.mount.yaw_deg - tm.yaw_deg, 360.0),
            cal.mount.pitch_deg - tm.pitch_deg,
            std::remainder(cal.mount.roll_deg - tm.roll_deg, 360.0), cal.std_deg(0), cal.std_deg(1),
            cal.std_deg(2), cal.height_m ? *cal.height_m - truth.height_m : NAN, cal.height_std_m);
      }
      if (c.drift && step_s >= 0 && t_s >= step_s) {
        if (!run.r.t_recal_s && cal.status == CalibrationStatus::kRecalibrating)
          run.r.t_recal_s = t_s - step_s;
        if (err > 0.2) run.last_bad_after_step_s = t_s - step_s;
      }
      run.r.rot_err_deg = err;
      run.r.height_err_pct =
          cal.height_m ? 100.0 * (*cal.height_m - truth.height_m) / truth.height_m : NAN;
      run.r.status = vcalib::toString(cal.status);
    }
    prev = std::move(cur);
  }
  const double end_s = sim.durationS();
  for (size_t k = 0; k < runners.size(); ++k) {
    Runner& run = runners[k];
    if (!run.last_bad_s)
      run.r.t_ok_s = 0.0;
    else if (*run.last_bad_s < end_s - 1.0)
      run.r.t_ok_s = *run.last_bad_s;
    if (c.drift) {
      if (!run.last_bad_after_step_s)
        run.r.t_new_s = 0.0;
      else if (*run.last_bad_after_step_s < end_s - step_s - 1.0)
        run.r.t_new_s = *run.last_bad_after_step_s;
    }
    if (!run.ms.empty()) {
      std::nth_element(run.ms.begin(),
                       run.ms.begin() + static_cast<std::ptrdiff_t>(run.ms.size() / 2),
                       run.ms.end());
      run.r.ms_per_pair = run.ms[run.ms.size() / 2];
    }
    report(c.name.c_str(), names[k].c_str(), run.r);
    std::string why;
    for (const auto& [reason, count] : run.cal->calibration().rejections)
      why += " " + reason + "=" + std::to_string(count);
    std::printf("|   %s rejections:%s\n", names[k].c_str(), why.c_str());
    // The final error per axis (estimate minus truth) and the lever arm against the scenario's.
    const vcalib::Calibration& cal = run.cal->calibration();
    const vcalib::MountingAngles e = vcalib::mountingFromRotation(cal.R_VtoC),
                                 t = vcalib::mountingFromRotation(
                                     sim.truth(sim.frameCount() - 1).R_VtoC);
    std::printf(
        "|   %s final error yaw %+.3f pitch %+.3f roll %+.3f deg, height %+.2f%%; 1-sigma %.3f / "
        "%.3f / %.3f deg, %.2f%%; lever arm %.2f m (%s, truth %.2f)\n",
        names[k].c_str(), std::remainder(e.yaw_deg - t.yaw_deg, 360.0), e.pitch_deg - t.pitch_deg,
        e.roll_deg - t.roll_deg, run.r.height_err_pct, cal.std_deg(0), cal.std_deg(1),
        cal.std_deg(2), cal.height_m ? 100.0 * cal.height_std_m / *cal.height_m : NAN,
        cal.lever_arm.x_m, vcalib::toString(cal.lever_arm.status), c.scenario.lever_arm_x_m);
    run.coverage.print(names[k]);
  }
}

std::vector<Case> cases(double seconds, uint64_t seed) {
  using vcalib::sim::MotionSegment;
  std::vector<Case> out;
  auto straight = [&](Scenario s, double speed) {
    s.motion = {MotionSegment{seconds, speed, speed, 0.0}};
    s.pixel_noise_sigma = 2.0;
    s.odometer_scale = 1.01;
    s.seed = seed;
    return s;
  };
  out.push_back({"front_640", straight(vcalib::sim::frontCameraScenario(640, 480), 15.0)});
  out.push_back({"left_640", straight(vcalib::sim::sideCameraScenario(640, 480), 6.0)});
  out.push_back({"rear_640", straight(vcalib::sim::rearCameraScenario(640, 480), 10.0)});

  Scenario hd = straight(vcalib::sim::frontCameraScenario(1280, 720), 15.0);
  hd.camera.k1 = -0.25;
  hd.motion = {MotionSegment{8, 15, 15, 0.0}, MotionSegment{6, 15, 15, 0.12},
               MotionSegment{5, 15, 15, 0.0}, MotionSegment{4, 15, 3, 0.0},
               MotionSegment{1.5, 3, 0, 0.0}, MotionSegment{3, 0, 0, 0.0},
               MotionSegment{6, 0, 12, 0.0},  MotionSegment{5, 12, 12, -0.1},
               MotionSegment{10, 14, 14, 0.0}};
  hd.other_vehicles = {vcalib::sim::OtherVehicle{-25.0, 3.5, 4.0},
                       vcalib::sim::OtherVehicle{-40.0, -3.5, 6.0}};
  out.push_back({"front_720_mix", hd});

  Scenario drift = straight(vcalib::sim::frontCameraScenario(640, 480), 15.0);
  drift.motion = {MotionSegment{20.0 + seconds, 15, 15, 0.0}};
  drift.mount_step_time_s = 20.0;
  drift.mount_step_delta = {0.0, 1.0, 0.0};
  out.push_back({"front_640_step", drift, true});

  // --scenario curve_<W>: the front drive in a steady curve of W deg/s (the yaw-rate gate's
  // measurement, docs/BENCHMARKS.md "Curves"); the gate lets every curve pair through.
  for (int w = 0; w <= 5; ++w) {
    Scenario curve = straight(vcalib::sim::frontCameraScenario(640, 480), 12.0);
    curve.motion = {MotionSegment{seconds, 12, 12, w * kDegToRad}};
    out.push_back({"curve_" + std::to_string(w), curve, false, 6.0 * kDegToRad, false});
  }
  // Real-car motion (sim "real": body pitch/roll like KITTI's OXTS, curves of 1-3 deg/s, graded
  // road, tree shadows, lever arm, CAN offset) on each camera, gated at the daemon's 3 deg/s.
  const double real_gate = 3.0 * kDegToRad;
  auto real = [&](Scenario base, double s, double speed_scale) {
    Scenario r = vcalib::sim::withRealCarMotion(base, s, speed_scale);
    r.odometer_scale = 1.01;
    r.seed = seed;
    return r;
  };
  out.push_back({"front_640_real", real(vcalib::sim::frontCameraScenario(640, 480), seconds, 1.0),
                 false, real_gate});
  out.push_back({"left_640_real", real(vcalib::sim::sideCameraScenario(640, 480), seconds, 0.5),
                 false, real_gate});
  out.push_back({"rear_640_real", real(vcalib::sim::rearCameraScenario(640, 480), seconds, 0.75),
                 false, real_gate});
  Scenario hd_real = real(vcalib::sim::frontCameraScenario(1280, 720), seconds, 1.0);
  hd_real.camera.k1 = -0.25;
  out.push_back({"front_720_real", hd_real, false, real_gate});
  Scenario step_real = real(vcalib::sim::frontCameraScenario(640, 480), 20.0 + seconds, 1.0);
  step_real.mount_step_time_s = 20.0;
  step_real.mount_step_delta = {0.0, 1.0, 0.0};
  out.push_back({"front_640_real_step", step_real, true, real_gate});
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 30.0;
  uint64_t seed = 1;  // --seed: the simulator's noise
  double roi_ratio =
      vcalib::RoadRoiRule{}.max_resolution_ratio;  // --roi-ratio: the derived far limit
  vcalib::CalibratorOptions base;                  // --roll-gradient G: deg per m/s^2
  std::string only;
  bool baseline = true;
  bool translation_only = false;  // --with-translation-only: also the Miksch et al. 2010 pair model
  bool allow_curves = false;
  std::vector<std::string> trackers = {"klt"};  // --tracker: the epipolar stage's tracker
  std::vector<std::string> rois = {"derived"};  // --roi: derived, fixed (1-8 m, |y| 4 m) or both
  vcalib::BlockMatchOptions bm;                 // --bm-refine N, --bm-wide-radius N (bm only)
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--seconds") && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--roi-ratio") && i + 1 < argc) {
      roi_ratio = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--roll-gradient") && i + 1 < argc) {
      base.roll_gradient_deg_per_m_s2 = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--filter") && i + 1 < argc) {  // iekf or paper003
      if (!vcalib::parseFilter(argv[++i], &base.filter)) {
        std::fprintf(stderr, "--filter: iekf or paper003\n");
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--pair-rotation") && i + 1 < argc) {
      // estimator.pair_rotation_source: vehicle (the default) or images
      const std::string r = argv[++i];
      if (r != "vehicle" && r != "images") {
        std::fprintf(stderr, "--pair-rotation: vehicle or images (got '%s')\n", r.c_str());
        return 2;
      }
      base.measurer.motion.refine_rotation = r == "images";
    } else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (!std::strcmp(argv[i], "--trace") && i + 1 < argc) {
      g_trace = std::fopen(argv[++i], "w");
      if (!g_trace) {
        std::fprintf(stderr, "--trace: cannot write %s\n", argv[i]);
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--scenario") && i + 1 < argc) {
      only = argv[++i];
    } else if (!std::strcmp(argv[i], "--with-translation-only")) {
      translation_only = true;
    } else if (!std::strcmp(argv[i], "--allow-curves")) {
      allow_curves = true;  // gate and measurer: |yaw rate| <= 0.1 rad/s instead of 1 deg/s
    } else if (!std::strcmp(argv[i], "--no-baseline")) {
      baseline = false;
    } else if (!std::strcmp(argv[i], "--bm-refine") && i + 1 < argc) {
      bm.refine_iterations = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--bm-wide-radius") && i + 1 < argc) {
      bm.search_radius_no_prediction_px = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--roi") && i + 1 < argc) {
      const std::string r = argv[++i];
      if (r == "derived" || r == "fixed")
        rois = {r};
      else if (r == "both")
        rois = {"derived", "fixed"};
      else {
        std::fprintf(stderr, "--roi: derived, fixed or both (got '%s')\n", r.c_str());
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--tracker") && i + 1 < argc) {
      const std::string t = argv[++i];
      if (t == "klt" || t == "bm")
        trackers = {t};
      else if (t == "both")
        trackers = {"klt", "bm"};
      else {
        std::fprintf(stderr, "--tracker: klt, bm or both (got '%s')\n", t.c_str());
        return 2;
      }
    } else {
      std::fprintf(
          stderr,
          "usage: %s [--seconds S] [--seed N] [--scenario front_640|left_640|rear_640|"
          "front_720_mix|front_640_step|{front_640,left_640,rear_640,front_720}_real|"
          "front_640_real_step|curve_0..curve_5|curves] [--allow-curves] "
          "[--no-baseline] [--trace FILE] [--with-translation-only] [--tracker klt|bm|both] "
          "[--roi derived|fixed|both] [--roi-ratio R] [--roll-gradient G] [--bm-refine N] "
          "[--bm-wide-radius N] [--filter iekf|paper003] [--pair-rotation vehicle|images]\n",
          argv[0]);
      return 2;
    }
  }
  {
    vcalib::TrackerOptions t;
    t.method = vcalib::TrackerOptions::Method::kBlockMatching;
    t.block_matching = bm;
    std::string why;
    if (!t.isValid(&why)) {
      std::fprintf(stderr, "--bm-*: %s\n", why.c_str());
      return 2;
    }
  }
  {
    vcalib::RoadRoiRule rule;
    rule.max_resolution_ratio = roi_ratio;
    std::string why;
    if (!rule.isValid(&why)) {
      std::fprintf(stderr, "--roi-ratio: %s\n", why.c_str());
      return 2;
    }
    base.measurer.rectify.roi_rule = rule;
    if (!base.isValid(&why)) {
      std::fprintf(stderr, "--roll-gradient: %s\n", why.c_str());
      return 2;
    }
  }
  if (!(seconds > 1.0)) {
    std::fprintf(stderr, "--seconds must be > 1\n");
    return 2;
  }
  cv::setNumThreads(1);
  std::printf(
      "Initial guess 2 deg off in yaw, pitch, roll and +10%% in height; odometer scale 1.01; "
      "pixel noise sigma 2; gate: speed >= 5 m/s, |yaw rate| <= 1 deg/s (3 deg/s on the *_real "
      "drives, 6 deg/s on curve_*), |accel| <= 1 m/s^2, |speed x yaw rate| <= 0.4 m/s^2 (not on "
      "curve_*).\n"
      "Times in seconds of drive time (t_ok: calibrated and <= 0.2 deg from then on; t_recal / "
      "t_new: after the 1 deg step).\n\n");
  std::printf("| %-14s | %-10s | %8s | %7s | %6s | %6s | %6s | %6s | %7s | %5s | %-13s |\n",
              "scenario", "method", "rot_deg", "h_err%", "t_cal", "t_ok", "t_rcal", "t_new",
              "ms/pair", "pairs", "final status");
  std::printf("|%s|\n", std::string(114, '-').c_str());
  for (const Case& c : cases(seconds, seed)) {
    const bool curve = c.name.rfind("curve_", 0) == 0;  // only when asked for: "curves" or one
    if ((only.empty() && !curve) || only == c.name || (curve && only == "curves"))
      run(c, baseline, trackers, rois, base, bm, allow_curves, translation_only);
  }
  if (g_trace) std::fclose(g_trace);
  return 0;
}
