// Embedding example: feeds a recorded drive's frames and vehicle samples to vcalib's pipeline.
//
// Usage: embed_calibration DRIVE_DIR YAW_DEG PITCH_DEG ROLL_DEG HEIGHT_M
// DRIVE_DIR holds frames/ (images and timestamps.txt), intrinsics.yaml and motion.csv
// (t,speed_m_s,yaw_rate_rad_s), as `vcalib sim-export --recording` writes them; the four numbers
// are the nominal mounting. Prints one line per status change and the final extrinsics.
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <vcalib/core/pipeline.h>
#include <vcalib/drivers/recorded/image_folder_source.h>
#include <vcalib/drivers/recorded/intrinsics.h>
#include <vcalib/drivers/recorded/motion_csv.h>
#include <vcalib/estimator/calibrator.h>

namespace {

int fail(const std::string& what) {
  std::fprintf(stderr, "embed_calibration: %s\n", what.c_str());
  return 1;
}

// t: seconds from the first frame.
void printResult(const vcalib::FrameResult& r, int64_t t0_ns, const vcalib::Calibration& c) {
  std::printf("t=%.2f s status=%s yaw=%.3f pitch=%.3f roll=%.3f height=%.4f\n",
              static_cast<double>(r.frame.t_ns - t0_ns) * 1e-9, vcalib::toString(c.status),
              c.mount.yaw_deg, c.mount.pitch_deg, c.mount.roll_deg, c.height_m.value_or(NAN));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 6)
    return fail("usage: embed_calibration DRIVE_DIR YAW_DEG PITCH_DEG ROLL_DEG HEIGHT_M");
  const std::string dir = argv[1];
  vcalib::Mounting nominal;
  nominal.angles = {std::atof(argv[2]), std::atof(argv[3]), std::atof(argv[4])};
  nominal.height_m = std::atof(argv[5]);

  // The camera, its vehicle data and its frames, read with vcalib::drivers.
  vcalib::CameraModel camera;
  std::string why;
  if (!vcalib::recorded::loadIntrinsics(dir + "/intrinsics.yaml", &camera, &why)) return fail(why);
  std::vector<vcalib::VehicleSample> samples;
  if (!vcalib::recorded::readMotionCsv(dir + "/motion.csv", &samples, &why)) return fail(why);
  vcalib::recorded::ImageFolderSource frames(dir);
  if (frames.open() != 0) return fail(frames.lastError());

  // The estimator and the pipeline around it (pairing, gating on the vehicle data, drift).
  vcalib::CalibratorOptions estimator;  // the defaults of docs/configuration.md
  std::unique_ptr<vcalib::PairCalibrator> calibrator =
      vcalib::makeCalibrator(camera, nominal, estimator);
  if (!calibrator) return fail("the estimator refuses the camera model or nominal mounting");
  vcalib::PipelineOptions options;
  options.camera = "front";
  options.nominal = nominal;
  if (!options.isValid(&why)) return fail(why);
  vcalib::Pipeline pipeline(std::move(calibrator), options);

  // Vehicle samples and frames in time order; a frame's result comes once its data is in.
  vcalib::CalibrationStatus status = vcalib::CalibrationStatus::kUncalibrated;
  int64_t t0_ns = -1;
  auto drain = [&] {
    while (const vcalib::FrameResult* r = pipeline.nextResult())
      if (pipeline.calibration().status != status) {
        status = pipeline.calibration().status;
        printResult(*r, t0_ns, pipeline.calibration());
      }
  };
  size_t next = 0;
  for (;;) {
    vcalib::Frame frame;
    const int rc = frames.read(&frame, 1000);
    if (rc == -ENODATA) break;
    if (rc != 0) {  // a missing or undecodable image: a dropped frame
      std::fprintf(stderr, "embed_calibration: %s (dropped)\n", frames.lastError().c_str());
      continue;
    }
    if (t0_ns < 0) t0_ns = frame.t_ns;
    for (; next < samples.size() && samples[next].t_ns <= frame.t_ns; ++next)
      pipeline.addVehicleSample(samples[next]);
    pipeline.addFrame(frame);
    drain();
  }
  for (; next < samples.size(); ++next) pipeline.addVehicleSample(samples[next]);
  pipeline.endOfStream();
  drain();

  const vcalib::Calibration& c = pipeline.calibration();
  std::printf("final status=%s pairs_used=%lld yaw=%.4f pitch=%.4f roll=%.4f height=%.4f\n",
              vcalib::toString(c.status),
              static_cast<long long>(pipeline.counters().frame_pairs_used), c.mount.yaw_deg,
              c.mount.pitch_deg, c.mount.roll_deg, c.height_m.value_or(NAN));
  return c.status == vcalib::CalibrationStatus::kCalibrated ? 0 : 2;
}
