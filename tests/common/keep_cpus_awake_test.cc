// component::KeepCpusAwake: the loops that keep a realtime run's CPUs from halting must run at the lowest
// priority (SCHED_IDLE, never an inherited SCHED_FIFO), one pinned to each CPU the process may use, and
// end with their owner.
#include <gtest/gtest.h>
#include <sched.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "mrlc/component.h"

namespace {

using mrlc::TimingConfig;
using mrlc::component::KeepCpusAwake;

TimingConfig Realtime(bool keep_cpus_awake) {
  TimingConfig timing;
  timing.mode = TimingConfig::Mode::kRealtime;
  timing.realtime_rate_Hz = 1000.0;
  timing.keep_cpus_awake = keep_cpus_awake;
  return timing;
}

/// The threads of this process under SCHED_IDLE, by thread id.
std::vector<pid_t> IdleThreads() {
  std::vector<pid_t> tids;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task")) {
    const pid_t tid = static_cast<pid_t>(std::stol(entry.path().filename().string()));
    if (sched_getscheduler(tid) == SCHED_IDLE) tids.push_back(tid);
  }
  return tids;
}

int AllowedCpus() {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  EXPECT_EQ(sched_getaffinity(0, sizeof allowed, &allowed), 0);
  return CPU_COUNT(&allowed);
}

TEST(KeepCpusAwake, OffByDefaultAndInLockstep) {
  EXPECT_EQ(KeepCpusAwake(Realtime(false)).threads(), 0u);
  TimingConfig lockstep = Realtime(true);
  lockstep.mode = TimingConfig::Mode::kLockstep;
  EXPECT_EQ(KeepCpusAwake(lockstep).threads(), 0u);
  EXPECT_TRUE(IdleThreads().empty());
}

TEST(KeepCpusAwake, OneIdleLoopPinnedToEachAllowedCpuUntilDestroyed) {
  const int cpus = AllowedCpus();
  {
    const KeepCpusAwake awake(Realtime(true));
    ASSERT_EQ(awake.threads(), static_cast<std::size_t>(cpus));
    // Settled when the constructor returns: no waiting, however busy the machine.
    const std::vector<pid_t> tids = IdleThreads();
    ASSERT_EQ(tids.size(), awake.threads());
    std::set<int> pinned_to;
    for (const pid_t tid : tids) {
      cpu_set_t set;
      CPU_ZERO(&set);
      ASSERT_EQ(sched_getaffinity(tid, sizeof set, &set), 0);
      ASSERT_EQ(CPU_COUNT(&set), 1) << "thread " << tid << " is not pinned to one CPU";
      for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu)
        if (CPU_ISSET(cpu, &set)) pinned_to.insert(cpu);
    }
    EXPECT_EQ(pinned_to.size(), static_cast<std::size_t>(cpus)) << "two loops share a CPU";
  }
  EXPECT_TRUE(IdleThreads().empty()) << "loops outlived their owner";
}

TEST(KeepCpusAwake, LoopsDoNotInheritSchedFifo) {
  sched_param fifo{};
  fifo.sched_priority = 1;
  if (sched_setscheduler(0, SCHED_FIFO, &fifo) != 0) GTEST_SKIP() << "SCHED_FIFO not permitted here";
  {
    const KeepCpusAwake awake(Realtime(true));
    EXPECT_EQ(awake.threads(), static_cast<std::size_t>(AllowedCpus()));
    EXPECT_EQ(IdleThreads().size(), awake.threads());
  }
  sched_param normal{};
  ASSERT_EQ(sched_setscheduler(0, SCHED_OTHER, &normal), 0);
}

}  // namespace
