// The endpoints matched with one of ours (participant.h's Writer and Reader keep one each).
#pragma once

#include <fastdds/rtps/common/Guid.h>
#include <fastdds/rtps/common/InstanceHandle.h>

#include <algorithm>
#include <mutex>
#include <vector>

namespace mrlc::dds {

/// The endpoints matched with one of ours, kept from the matched-status callbacks (Fast DDS 2.9 does
/// not implement get_matched_publications / get_matched_subscriptions). A callback's count change can read
/// 0 (a get_*_matched_status() call in between resets it; seen with 20 participants starting at once): then
/// the total count says whether the endpoint of the handle came or went.
class MatchedSet {
 public:
  void update(const eprosima::fastrtps::rtps::InstanceHandle_t& handle, int change, int total) {
    eprosima::fastrtps::rtps::GUID_t guid;
    eprosima::fastrtps::rtps::iHandle2GUID(guid, handle);
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = std::find(guids_.begin(), guids_.end(), guid);
    const int known = static_cast<int>(guids_.size());
    if (change > 0 || (change == 0 && total > known)) {
      if (it == guids_.end()) guids_.push_back(guid);
    } else if (change < 0 || (change == 0 && total < known)) {
      if (it != guids_.end()) guids_.erase(it);
    }
  }
  std::vector<eprosima::fastrtps::rtps::GUID_t> snapshot() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return guids_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<eprosima::fastrtps::rtps::GUID_t> guids_;
};

}  // namespace mrlc::dds
