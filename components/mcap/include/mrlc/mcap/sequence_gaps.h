// sequence_gaps.h -- the samples a recording misses: gaps in each writer's sequence numbers (the number a
// Message record's `sequence` field holds). A reader that fell behind a KEEP_LAST writer, or a best-effort
// one, loses samples; rosbag2 users ask for exactly this count. Plain C++: the recorders (mrlc_topic
// record, the logger's run.mcap) key it by the writer's GUID.
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <string>

namespace mrlc::mcap {

class SequenceGaps {
 public:
  /// Sample `sequence` (1, 2, ... per writer) of `writer` was received.
  void add(const std::string& writer, std::int64_t sequence) {
    const auto [it, first] = last_.emplace(writer, sequence);
    if (first) {
      // A reader that matched late never saw the first ones: not lost to it, but said.
      before_first_ += sequence > 1 ? static_cast<std::uint64_t>(sequence - 1) : 0;
      return;
    }
    if (sequence > it->second + 1) lost_ += static_cast<std::uint64_t>(sequence - it->second - 1);
    it->second = std::max(it->second, sequence);
  }

  /// Samples between the first and the last received of each writer that never came.
  std::uint64_t lost() const { return lost_; }
  /// Samples the writers had sent before the first one received.
  std::uint64_t before_first() const { return before_first_; }
  /// Writers seen.
  std::size_t writers() const { return last_.size(); }

 private:
  std::map<std::string, std::int64_t> last_;  ///< the highest sequence number received, per writer
  std::uint64_t lost_ = 0;
  std::uint64_t before_first_ = 0;
};

}  // namespace mrlc::mcap
