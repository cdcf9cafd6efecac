#include "mrlc/stop.h"

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <utility>

namespace mrlc::component {

namespace {
std::mutex g_mutex;
std::condition_variable g_wake;
std::atomic<bool> g_stop{false};  // set under g_mutex, so that no waiter misses it; read freely
}  // namespace

void start_signal_thread(std::function<void(const char*)> on_signal) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set, on_signal = std::move(on_signal)] {
    int signal_number = 0;
    while (sigwait(&set, &signal_number) == 0) {
      if (on_signal) on_signal(signal_number == SIGINT ? "SIGINT" : "SIGTERM");
      request_stop();
    }
  }).detach();
}

bool stop_requested() { return g_stop.load(); }

void request_stop() {
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_stop = true;
  }
  g_wake.notify_all();
}

bool wait_for_stop(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(g_mutex);
  return g_wake.wait_for(lock, timeout, [] { return g_stop.load(); });
}

bool wait_for_stop_until(std::chrono::steady_clock::time_point until) {
  std::unique_lock<std::mutex> lock(g_mutex);
  return g_wake.wait_until(lock, until, [] { return g_stop.load(); });
}

void wait_until_stopped() {
  std::unique_lock<std::mutex> lock(g_mutex);
  g_wake.wait(lock, [] { return g_stop.load(); });
}

}  // namespace mrlc::component
