// How the logger's run ended: the status of metadata.yaml and of run.mcap's metadata. Plain C++ (no DDS), so
// that its texts, which those files keep, have a unit test (tests/logger).
#pragma once

#include <string>
#include <utility>

namespace mrlc {

struct RunStatus {
  enum class Kind {
    kRunning,             ///< not ended (yet): what a run that never reached its end leaves
    kStoppedBeforePeers,  ///< stopped before every peer matched: nothing recorded
    kStoppedAtTrial,      ///< stopped at trial `count`: the complete trials before it written
    kCompleted,           ///< every trial recorded
    kCompletedWithGaps,   ///< the run ended with `count` trials not recorded (exit 1)
    kFailed,              ///< the role failed with `detail`
  };
  Kind kind = Kind::kRunning;
  long long count = 0;  ///< the trial (kStoppedAtTrial) or the trials not recorded (kCompletedWithGaps)
  std::string detail;   ///< kFailed: the error

  static RunStatus failed(std::string what) { return {Kind::kFailed, 0, std::move(what)}; }
};

/// "running", "stopped before every peer matched", "stopped at trial 3", "completed",
/// "completed with 2 trial(s) not recorded", "failed: <what>".
inline std::string to_string(const RunStatus& status) {
  using Kind = RunStatus::Kind;
  switch (status.kind) {
    case Kind::kRunning:
      return "running";
    case Kind::kStoppedBeforePeers:
      return "stopped before every peer matched";
    case Kind::kStoppedAtTrial:
      return "stopped at trial " + std::to_string(status.count);
    case Kind::kCompleted:
      return "completed";
    case Kind::kCompletedWithGaps:
      return "completed with " + std::to_string(status.count) + " trial(s) not recorded";
    case Kind::kFailed:
      return "failed: " + status.detail;
  }
  return "?";
}

}  // namespace mrlc
