// Drift detection against the measurement rate: how soon the calibrator goes "recalibrating"
// after a 1 deg mounting step, and how often it does so without one, on synthetic streams.
// Usage: drift_detection [--seeds N] [--drift-window-s S]   (a Markdown table for BENCHMARKS.md)
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "estimator/measurement_stream.h"
#include "vcalib/estimator/calibrator_core.h"

namespace {

using vcalib::CalibrationStatus;

struct Noise {
  const char* name;
  double sigma_deg;
  double outlier_fraction;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 200;
  vcalib::CalibratorOptions options;  // the defaults, as the daemon uses them
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) {
      seeds = std::max(1, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--drift-window-s") == 0 && i + 1 < argc) {
      options.drift_window_s = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--filter") == 0 && i + 1 < argc &&
               vcalib::parseFilter(argv[i + 1], &options.filter)) {
      ++i;
    } else {
      std::fprintf(stderr, "usage: %s [--seeds N] [--drift-window-s S] [--filter iekf|paper003]\n",
                   argv[0]);
      return 2;
    }
  }
  std::string why;
  if (!vcalib::validateCalibratorTunables(options, &why)) {
    std::fprintf(stderr, "drift_detection: %s\n", why.c_str());
    return 2;
  }
  vcalib::Mounting nominal;
  nominal.angles = {0.0, 5.0, 0.0};
  nominal.height_m = 1.4;
  const Eigen::Matrix3d R_before = vcalib::rotationFromMounting({0.5, 5.5, 0.0});
  const Eigen::Matrix3d R_after = vcalib::rotationFromMounting({0.5, 6.5, 0.0});
  const Noise noises[] = {{"clean (sigma 0.05 deg)", 0.05, 0.0},
                          {"noisy (0.3 deg, 30% outliers)", 0.3, 0.3},
                          {"very noisy (0.5 deg, 10% outliers)", 0.5, 0.1}};
  const int after_step = 600;  // measurements after the step (and in the steady stream)
  std::printf(
      "| measurements/s | stream | detected | latency median / p90 / max (s) | "
      "false decisions per hour of measurements |\n|---|---|---|---|---|\n");
  for (const double rate_hz : {1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 30.0}) {
    const auto period_ns = static_cast<int64_t>(1e9 / rate_hz);
    for (const Noise& noise : noises) {
      std::vector<double> latency_s;
      int false_decisions = 0;
      double steady_hours = 0.0;
      for (int seed = 0; seed < seeds; ++seed) {
        vcalib::MeasurementStream s(static_cast<uint64_t>(seed), noise.sigma_deg,
                                    noise.outlier_fraction);
        vcalib::CalibratorCore stepped(nominal, options), steady(nominal, options);
        int i = 0;
        for (; stepped.calibration().status != CalibrationStatus::kCalibrated && i < 5000; ++i) {
          stepped.update(i * period_ns, s.next(R_before, 1.4));
          steady.update(i * period_ns, s.next(R_before, 1.4));
        }
        const int step = i + 80;  // soon after "calibrated", when the filter follows fastest
        std::optional<int> detected;
        for (; i < step + after_step; ++i) {
          const vcalib::Calibration& c =
              stepped.update(i * period_ns, s.next(i < step ? R_before : R_after, 1.4));
          steady.update(i * period_ns, s.next(R_before, 1.4));
          if (i >= step && !detected && c.status == CalibrationStatus::kRecalibrating)
            detected = i - step;
        }
        if (detected) latency_s.push_back(*detected / rate_hz);
        const auto& r = steady.calibration().rejections;
        false_decisions += r.count("drift_detected") ? static_cast<int>(r.at("drift_detected")) : 0;
        steady_hours += i / rate_hz / 3600.0;
      }
      char latency[64] = "-";  // no detection: no latency
      if (!latency_s.empty())
        std::snprintf(latency, sizeof latency, "%.1f / %.1f / %.1f", percentile(latency_s, 0.5),
                      percentile(latency_s, 0.9),
                      *std::max_element(latency_s.begin(), latency_s.end()));
      std::printf("| %.0f | %s | %zu/%d | %s | %.2f |\n", rate_hz, noise.name, latency_s.size(),
                  seeds, latency, false_decisions / steady_hours);
    }
  }
  return 0;
}
