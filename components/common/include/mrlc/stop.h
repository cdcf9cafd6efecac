// Stopping on SIGINT/SIGTERM, for every MRLC executable (components and tools alike).
//
// The signals are blocked in every thread and collected by one thread of their own (sigwait), so no work
// happens in a signal handler and DDS threads are never interrupted; they turn into stop_requested().
#pragma once

#include <chrono>
#include <functional>

namespace mrlc::component {

/// Blocks SIGINT and SIGTERM in the calling thread (so in every thread it creates afterwards: call it
/// first in main) and starts the thread that waits for them. on_signal, if given, runs in that thread
/// with the signal's name before the stop is requested (e.g. to log it).
void start_signal_thread(std::function<void(const char*)> on_signal = {});

/// True once SIGINT or SIGTERM arrived (or request_stop() was called).
bool stop_requested();
void request_stop();
/// Sleeps until stop is requested or the timeout passes; returns stop_requested().
bool wait_for_stop(std::chrono::milliseconds timeout);
/// Sleeps until stop is requested or `until` (steady clock); returns stop_requested().
bool wait_for_stop_until(std::chrono::steady_clock::time_point until);
/// Sleeps until stop is requested.
void wait_until_stopped();

}  // namespace mrlc::component
