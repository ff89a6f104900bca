// FrameSource: the interface every camera driver and recorded-drive reader implements.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "vcalib/estimator/types.h"

namespace vcalib {

enum class SourceState {
  kClosed,        ///< not opened
  kStreaming,     ///< frames arriving
  kStalled,       ///< open, but no frame for too long
  kDisconnected,  ///< device gone (ENODEV/EIO) or format changed; reopening with back-off
  kEndOfStream,   ///< a recording has no more frames
};
const char* toString(SourceState state);

struct FrameSourceStats {
  int64_t frames = 0;   ///< frames delivered
  int64_t dropped = 0;  ///< frames lost, from sequence-number gaps
  int64_t reopens = 0;  ///< successful reopen after a fault
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Opens the source. 0 on success, -errno on failure (with the reason logged).
  virtual int open() = 0;
  virtual void close() = 0;
  /// Waits up to timeout_ms for the next frame. 0: *frame filled; -EAGAIN: no frame yet
  /// (timeout, stall or reopening); -ENODATA: end of a recording; other -errno: fatal.
  virtual int read(Frame* frame, int timeout_ms) = 0;
  virtual SourceState state() const = 0;
  virtual FrameSourceStats stats() const = 0;
  /// Number of frames of a recording, when known (for progress bars).
  virtual std::optional<int64_t> frameCount() const { return std::nullopt; }
  /// Nominal frame period, ns (0 when unknown).
  virtual int64_t framePeriodNs() const { return 0; }
};

}  // namespace vcalib
