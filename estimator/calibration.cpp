// Calibration status names (the result JSON and LCM contract).
#include "vcalib/estimator/calibration.h"

namespace vcalib {

const char* toString(CalibrationStatus status) {
  switch (status) {
    case CalibrationStatus::kUncalibrated:
      return "uncalibrated";
    case CalibrationStatus::kCalibrating:
      return "calibrating";
    case CalibrationStatus::kCalibrated:
      return "calibrated";
    case CalibrationStatus::kRecalibrating:
      return "recalibrating";
    case CalibrationStatus::kInvalid:
      return "invalid";
  }
  return "uncalibrated";
}

const char* toString(ObservedStatus status) {
  switch (status) {
    case ObservedStatus::kUnknown:
      return "unknown";
    case ObservedStatus::kObserving:
      return "observing";
    case ObservedStatus::kKnown:
      return "known";
  }
  return "unknown";
}

bool parseCalibrationStatus(const std::string& name, CalibrationStatus* status) {
  for (auto s : {CalibrationStatus::kUncalibrated, CalibrationStatus::kCalibrating,
                 CalibrationStatus::kCalibrated, CalibrationStatus::kRecalibrating,
                 CalibrationStatus::kInvalid}) {
    if (name == toString(s)) {
      *status = s;
      return true;
    }
  }
  return false;
}

}  // namespace vcalib
