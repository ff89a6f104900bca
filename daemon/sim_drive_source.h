// SimDriveSource: the simulated drive as vcalibd's camera, with its vehicle samples and pacing.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "daemon/config.h"
#include "daemon/runtime_queues.h"
#include "daemon/sim_drive.h"
#include "daemon/simulated_camera.h"

namespace vcalib {

/// Serves the frames of a SimDrive (rendered on read(), or all at open() with
/// camera.sim.prerender), then -ENODATA. Before each frame it hands the simulated vehicle's
/// samples since the previous frame to the vehicle input, as the CAN thread hands the bus's.
/// With camera.sim.realtime, read() paces both: frame i is delivered at the first read() plus i
/// frame periods, each sample at its own time on that clock; without it, as fast as it is read.
/// read() and open()/close() belong to one thread; state(), stats() and the accessors below may
/// be called from others.
class SimDriveSource final : public SimulatedCamera {
 public:
  /// `vehicle_input`: where the simulated vehicle's samples go; null when the vehicle is not
  /// simulated (vehicle.source none). It must outlive the source.
  SimDriveSource(std::unique_ptr<SimDrive> drive, const CameraConfig& camera,
                 InputQueues* vehicle_input);
  SimDriveSource(const SimDriveSource&) = delete;
  SimDriveSource& operator=(const SimDriveSource&) = delete;

  /// Pre-renders the whole drive with camera.sim.prerender (logged). Always 0.
  int open() override;
  void close() override;
  /// 0 with the next frame, once it (and the samples before it) are due; the wait is at most
  /// one frame period, whatever timeout_ms. -ENODATA after the last frame; -EBADF when not open.
  int read(Frame* frame, int timeout_ms) override;
  SourceState state() const override { return state_; }
  FrameSourceStats stats() const override;
  std::optional<int64_t> frameCount() const override { return drive_->frameCount(); }
  int64_t framePeriodNs() const override { return drive_->framePeriodNs(); }

  const CameraModel& cameraModel() const override { return drive_->camera(); }
  bool realtime() const override { return realtime_; }
  /// Paced: set at the first frame, none before it.
  std::optional<int64_t> monotonicOffsetNs() const override;
  /// Not the pre-rendering.
  double renderCpuS() const override { return render_cpu_s_; }
  SimulatedTruth newestTruth() const override;
  /// The drive (its simulator's truth).
  const SimDrive& drive() const { return *drive_; }

 private:
  /// The vehicle samples of (the previous frame's time, t_ns], each when due (paced).
  void deliverVehicleSamples(int64_t index, int64_t t_ns);

  std::unique_ptr<SimDrive> drive_;
  const bool realtime_;
  const bool prerender_;
  InputQueues* vehicle_input_;
  std::atomic<SourceState> state_{SourceState::kClosed};
  std::vector<Frame> prerendered_;                 ///< camera.sim.prerender: the whole drive
  int64_t next_ = 0;                               ///< index of the next frame
  std::atomic<int64_t> frames_{0};                 ///< frames delivered
  int64_t start_mono_ns_ = 0;                      ///< the first read(): frame 0 is due then
  int64_t prev_t_ns_ = 0;                          ///< drive time of the previous frame
  static constexpr int64_t kNoOffset = INT64_MIN;  ///< before the first frame
  std::atomic<int64_t> mono_offset_ns_{kNoOffset};
  std::atomic<double> render_cpu_s_{0.0};
};

/// The SimulatedCameraFactory of the simulator (vcalib simulate, the tests).
int openSimDriveSource(const DaemonConfig& config, InputQueues* vehicle_input,
                       std::unique_ptr<SimulatedCamera>* out);

}  // namespace vcalib
