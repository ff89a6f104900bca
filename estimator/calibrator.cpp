// makeCalibrator (PairMeasurer + CalibratorCore) and CalibratorOptions::isValid.
#include "vcalib/estimator/calibrator.h"

#include "vcalib/estimator/calibrator_core.h"

namespace vcalib {

bool CalibratorOptions::isValid(std::string* why) const {
  return validateCalibratorTunables(*this, why) && measurer.isValid(why);
}

const char* toString(CalibratorOptions::Filter filter) {
  return filter == CalibratorOptions::Filter::kIekf ? "iekf" : "paper003";
}

bool parseFilter(const std::string& name, CalibratorOptions::Filter* filter) {
  if (name == "iekf") {
    *filter = CalibratorOptions::Filter::kIekf;
  } else if (name == "paper003") {
    *filter = CalibratorOptions::Filter::kPaper003;
  } else {
    return false;
  }
  return true;
}

namespace {

/// The vcalib method: one PairMeasurer measurement per frame pair, filtered by CalibratorCore.
class VcalibCalibrator final : public PairCalibrator {
 public:
  VcalibCalibrator(const CameraModel& camera, const Mounting& nominal,
                   const CalibratorOptions& options)
      : measurer_(camera, options.measurer), core_(nominal, options) {}

  const Calibration& feed(const Frame& prev, const Frame& cur, const PairMotion& motion,
                          PairDiagnostics* diag) override {
    const PairMeasurement m =
        measurer_.measure(prev, cur, motion, core_.rotation(), core_.heightPrior(), diag);
    return core_.update(cur.t_ns, m);
  }
  bool observesCurves() const override { return true; }
  const Calibration& observeCurve(const Frame& prev, const Frame& cur, const PairMotion& motion,
                                  PairDiagnostics* diag) override {
    return core_.observeCurve(
        measurer_.measure(prev, cur, motion, core_.rotation(), core_.heightPrior(), diag));
  }
  const Calibration& calibration() const override { return core_.calibration(); }
  CalibratorState state() const override { return core_.state(); }
  bool restore(const CalibratorState& state, std::string* why) override {
    return core_.restore(state, why);
  }

 private:
  PairMeasurer measurer_;
  CalibratorCore core_;
};

}  // namespace

std::unique_ptr<PairCalibrator> makeCalibrator(const CameraModel& camera, const Mounting& nominal,
                                               const CalibratorOptions& options) {
  if (!camera.isValid(nullptr) || !options.isValid(nullptr) || !(nominal.height_m > 0.0))
    return nullptr;
  return std::make_unique<VcalibCalibrator>(camera, nominal, options);
}

}  // namespace vcalib
