#pragma once
// What an arm that can record its session offers the paint stage: a 3D replay (glTF binary) of
// every execute() between start and finish. The simulated studio is one; a real arm is not.

#include <cstdint>
#include <vector>

namespace easel::pipeline {

class SessionRecording {
 public:
  virtual ~SessionRecording() = default;
  /// Records every execute() from now on (link poses, each painted stroke).
  virtual void start_recording() = 0;
  /// The recording since start_recording() as `recording.glb` bytes, the final canvas on top.
  /// Stops recording.
  [[nodiscard]] virtual std::vector<std::uint8_t> finish_recording() = 0;
};

}  // namespace easel::pipeline
