// What the role adapters' tests (tests/plant, servo, force_sensor, learner) share: the private domain, test
// participants that stand in for an adapter's peers or for a stranger, and a queue of the samples a test
// reader received, waited for with a timeout. Include it after every other header: the generated TypeObject
// code it includes makes Eigen's enum compares ambiguous in Eigen code instantiated after it.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "mrlc/dds/participant.h"
#include "mrlc/dds/peers.h"

#include <mrlc_idl/mrlcPubSubTypes.h>
#include <mrlc_idl/mrlcTypeObject.h>

namespace mrlc::adapter_test {

/// $MRLC_TEST_DOMAIN (ctest sets each test's own), or `fallback`.
inline int domain(int fallback) {
  const char* text = std::getenv("MRLC_TEST_DOMAIN");
  return text != nullptr ? std::atoi(text) : fallback;
}

/// A participant of the test on `domain`, announcing `role` with the run token of the environment
/// ($MRLC_RUN_TOKEN, which the adapter's node reads too), or nothing when `role` is empty: a stranger.
inline std::unique_ptr<dds::Participant> participant(int domain, const std::string& name, const std::string& role) {
  dds::ParticipantOptions options;
  options.domain_id = static_cast<std::uint32_t>(domain);
  options.profiles_file = dds::default_profiles_file();
  options.name = name;
  options.type_object_registrars = {&registermrlcTypes};
  if (!role.empty()) options.user_data = dds::peer_user_data({dds::run_token_from_environment(), role, 0});
  return std::make_unique<dds::Participant>(options);
}

/// The samples a test reader received, in order of arrival.
template <class Sample>
class Arrivals {
 public:
  void add(const Sample& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    samples_.push_back(s);
    arrived_.notify_all();
  }
  /// The next sample, or nothing within `timeout`.
  std::optional<Sample> next(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!arrived_.wait_for(lock, timeout, [this] { return !samples_.empty(); })) return std::nullopt;
    Sample s = samples_.front();
    samples_.pop_front();
    return s;
  }

 private:
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::deque<Sample> samples_;
};

/// Waits until `done()` holds, at most `timeout`; whether it does.
template <class Done>
bool eventually(Done&& done, std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done())
    if (std::chrono::steady_clock::now() > deadline)
      return false;
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return true;
}

}  // namespace mrlc::adapter_test
