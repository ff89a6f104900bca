// SimDriveSource: renders the simulated drive's frames, hands over its vehicle samples, paces both.
#include "daemon/sim_drive_source.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <thread>
#include <utility>

#include "daemon/run_clock.h"
#include "vcalib/drivers/log.h"

namespace vcalib {
namespace {

constexpr char kLog[] = "vcalibd";

void sleepUntil(int64_t due_mono_ns) {
  const int64_t wait_ns = due_mono_ns - monotonicNs();
  if (wait_ns > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait_ns));
}

}  // namespace

SimDriveSource::SimDriveSource(std::unique_ptr<SimDrive> drive, const CameraConfig& camera,
                               InputQueues* vehicle_input)
    : drive_(std::move(drive)),
      realtime_(camera.sim_realtime),
      prerender_(camera.sim_prerender),
      vehicle_input_(vehicle_input) {}

int SimDriveSource::open() {
  next_ = 0;
  frames_ = 0;
  prerendered_.clear();
  if (prerender_) {
    const double cpu0 = cpuSeconds(CLOCK_THREAD_CPUTIME_ID);
    size_t bytes = 0;
    prerendered_.reserve(static_cast<size_t>(drive_->frameCount()));
    for (int64_t i = 0; i < drive_->frameCount(); ++i) {
      prerendered_.push_back(drive_->render(i));
      bytes += prerendered_.back().gray.total() * prerendered_.back().gray.elemSize();
    }
    VCALIB_LOG_NOTICE(kLog, "pre-rendered %zu frames (%zu MiB) in %.1f s CPU", prerendered_.size(),
                      bytes >> 20, cpuSeconds(CLOCK_THREAD_CPUTIME_ID) - cpu0);
  }
  state_ = SourceState::kStreaming;
  return 0;
}

void SimDriveSource::close() {
  state_ = SourceState::kClosed;
}

int SimDriveSource::read(Frame* frame, int /*timeout_ms*/) {
  if (state_ == SourceState::kClosed) return -EBADF;
  const int64_t i = next_;
  if (i >= drive_->frameCount()) {
    state_ = SourceState::kEndOfStream;
    return -ENODATA;
  }
  if (i == 0) start_mono_ns_ = monotonicNs();
  const double cpu0 = cpuSeconds(CLOCK_THREAD_CPUTIME_ID);
  Frame f = prerendered_.empty() ? drive_->render(i) : std::move(prerendered_[i]);
  render_cpu_s_ = render_cpu_s_ + (cpuSeconds(CLOCK_THREAD_CPUTIME_ID) - cpu0);
  if (i == 0) mono_offset_ns_ = start_mono_ns_ - f.t_ns;  // frame i is due at start + i period
  if (vehicle_input_) deliverVehicleSamples(i, f.t_ns);
  prev_t_ns_ = f.t_ns;
  if (realtime_) sleepUntil(start_mono_ns_ + i * drive_->framePeriodNs());
  next_ = i + 1;
  frames_ = i + 1;
  *frame = std::move(f);
  return 0;
}

void SimDriveSource::deliverVehicleSamples(int64_t index, int64_t t_ns) {
  const int64_t t0_ns = index == 0 ? t_ns - 1'000'000'000 : prev_t_ns_;
  for (const VehicleSample& s : drive_->vehicleSamples(t0_ns, t_ns + 1)) {
    if (realtime_) sleepUntil(s.t_ns + mono_offset_ns_);  // as the CAN bus delivers them
    vehicle_input_->addVehicleSample(s);
  }
  vehicle_input_->can_frames = static_cast<int64_t>(drive_->decoderStats().frames);
  vehicle_input_->can_errors = static_cast<int64_t>(drive_->decoderStats().decode_errors);
}

FrameSourceStats SimDriveSource::stats() const {
  FrameSourceStats s;
  s.frames = frames_;
  return s;
}

std::optional<int64_t> SimDriveSource::monotonicOffsetNs() const {
  const int64_t offset_ns = mono_offset_ns_.load();
  // Before the first frame there is no clock yet: a made-up offset would move the pipeline's
  // clock far ahead of the frames, and they would all be judged without their vehicle data.
  if (!realtime_ || offset_ns == kNoOffset) return std::nullopt;
  return offset_ns;
}

SimulatedTruth SimDriveSource::newestTruth() const {
  const int64_t newest = std::max<int64_t>(0, frames_.load() - 1);
  const sim::FrameTruth t = drive_->simulator().truth(newest);
  SimulatedTruth truth;
  truth.R_VtoC = t.R_VtoC;
  truth.mount = t.mount;
  truth.height_m = t.height_m;
  return truth;
}

int openSimDriveSource(const DaemonConfig& config, InputQueues* vehicle_input,
                       std::unique_ptr<SimulatedCamera>* out) {
  auto drive = std::make_unique<SimDrive>(config.camera);
  const bool sim_vehicle = config.vehicle.source == VehicleConfig::Source::kSim;
  std::string why;
  if (sim_vehicle && !drive->configureVehicle(config.vehicle.signals, &why)) {
    VCALIB_LOG_ERROR(kLog, "vehicle: %s", why.c_str());
    return kExitConfig;
  }
  *out = std::make_unique<SimDriveSource>(std::move(drive), config.camera,
                                          sim_vehicle ? vehicle_input : nullptr);
  return 0;
}

}  // namespace vcalib
