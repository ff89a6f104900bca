// Names of frame-source states (published in vcalib.status_t.camera_state).
#include "vcalib/drivers/camera/frame_source.h"

namespace vcalib {

const char* toString(SourceState state) {
  switch (state) {
    case SourceState::kClosed:
      return "closed";
    case SourceState::kStreaming:
      return "streaming";
    case SourceState::kStalled:
      return "stalled";
    case SourceState::kDisconnected:
      return "disconnected";
    case SourceState::kEndOfStream:
      return "end_of_stream";
  }
  return "closed";
}

}  // namespace vcalib
