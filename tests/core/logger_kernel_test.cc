// The logger kernel (kernels/logger_kernel.h), what the DDS logger assembles and writes: trials written
// in order whatever order their samples come in, duplicates dropped and conflicts reported, the give-up
// policy on a time axis given by the test (no waiting), a pause left out, a restarted trial, a resumed run,
// the slots running out, and what is written.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "mrlc/disturbance.h"
#include "mrlc/experiment.h"
#include "mrlc/kernels/logger_kernel.h"
#include "mrlc/learning.h"
#include "scenario.h"

namespace mrlc {
namespace {

using namespace std::chrono_literals;
using Action = LoggerKernel::Action;
using Clock = LoggerKernel::Clock;
using Stream = TrialAssembler::Stream;
using Verdict = TrialAssembler::Verdict;

constexpr int kSteps = 40;
constexpr int kChunk = 16;  // steps per chunk in these tests
const Clock::time_point t0 = Clock::time_point() + 1000s;
constexpr auto kSilence = 30s;

Config short_paper(int trials = 6) {
  return testing::load_scenario(
      "paper", {"task.steps=" + std::to_string(kSteps), "experiment.trials=" + std::to_string(trials)});
}

/// What the plant, the force sensor and the learner send of one trial (run in process).
struct Trial {
  TrialRecord record;
  TrialSummary summary;
  FeedforwardProfile m;
};

Trial run(const Config& config, int k) {
  Experiment experiment(config);
  Trial t;
  for (int j = 0; j < kSteps; ++j) t.m.emplace_back(0.01 * (k + 1) * j, -0.002 * j, 0.003 * j);
  experiment.run_trial(k, t.m, t.record);
  t.summary = experiment.summarise(t.record);
  return t;
}

/// A plant_trace chunk of steps first .. first + kChunk - 1 (states to N, commands below N), as the DDS
/// logger's add: checked whole, then added; held: the steps whose command the plant held.
const char* plant_chunk(LoggerKernel& kernel, const Trial& t, int first, Clock::time_point now,
                        std::vector<int> held = {}) {
  const int k = t.record.trial;
  return kernel.chunk(
      RecordedTopic::kPlantTrace, k, static_cast<std::uint32_t>(first), now,
      [&](TrialAssembler& a, std::vector<char>& held_flags) {
        const int states = std::min(kChunk, kSteps + 1 - first);
        const int commands = std::max(0, std::min(kChunk, kSteps - first));
        const auto kk = static_cast<std::uint32_t>(k), f = static_cast<std::uint32_t>(first);
        if (const Verdict v = a.check_chunk(Stream::kJointState, kk, f, states); v != Verdict::kAccepted) return v;
        for (int j = first; j < first + states; ++j) {
          const auto s = static_cast<std::size_t>(j);
          a.add_joint_state(kk, static_cast<std::uint32_t>(j), t.record.measured[s]);
          a.add_plant_state(kk, static_cast<std::uint32_t>(j), t.record.true_state[s], t.record.force_true[s]);
        }
        for (int j = first; j < first + commands; ++j) {
          const auto s = static_cast<std::size_t>(j);
          a.add_command(kk, static_cast<std::uint32_t>(j), t.record.command[s], t.record.feedforward[s]);
        }
        for (const int j : held) held_flags[static_cast<std::size_t>(j)] = 1;
        return Verdict::kAccepted;
      });
}

/// A force_trace chunk; `offset` changes the forces (another writer's).
const char* force_chunk(LoggerKernel& kernel, const Trial& t, int first, Clock::time_point now, double offset = 0) {
  const int k = t.record.trial;
  return kernel.chunk(RecordedTopic::kForceTrace, k, static_cast<std::uint32_t>(first), now,
                      [&](TrialAssembler& a, std::vector<char>&) {
                        const int states = std::min(kChunk, kSteps + 1 - first);
                        const auto kk = static_cast<std::uint32_t>(k), f = static_cast<std::uint32_t>(first);
                        if (const Verdict v = a.check_chunk(Stream::kForce, kk, f, states); v != Verdict::kAccepted) {
                          if (v != Verdict::kDuplicate) return v;
                          // A repeat: the same values, or another writer's (as dds::add_chunk compares them).
                          for (int j = first; j < first + states; ++j)
                            if (a.record().force_measured[static_cast<std::size_t>(j)] !=
                                t.record.force_measured[static_cast<std::size_t>(j)] + Vec3::Constant(offset))
                              return Verdict::kConflict;
                          return v;
                        }
                        for (int j = first; j < first + states; ++j)
                          a.add_force(kk, static_cast<std::uint32_t>(j),
                                      t.record.force_measured[static_cast<std::size_t>(j)] + Vec3::Constant(offset));
                        return Verdict::kAccepted;
                      });
}

/// Every sample of a trial: START, the profile, the traces from the last chunk to the first, the summary.
void send_all(LoggerKernel& kernel, const Trial& t, Clock::time_point now, bool with_summary = true) {
  ASSERT_EQ(kernel.start(t.record.trial, kSteps, now), nullptr);
  ASSERT_EQ(kernel.profile(t.record.trial, t.m, now), nullptr);
  for (int first = (kSteps / kChunk) * kChunk; first >= 0; first -= kChunk) {
    ASSERT_EQ(force_chunk(kernel, t, first, now), nullptr) << "step " << first;
    ASSERT_EQ(plant_chunk(kernel, t, first, now), nullptr) << "step " << first;
  }
  if (with_summary) {
    ASSERT_EQ(kernel.summary(t.summary, 0, now), nullptr);
  }
}

/// Every trace chunk of a trial, the last first.
void send_all_traces(LoggerKernel& kernel, const Trial& t, Clock::time_point now) {
  ASSERT_EQ(kernel.start(t.record.trial, kSteps, now), nullptr);
  for (int first = (kSteps / kChunk) * kChunk; first >= 0; first -= kChunk) {
    ASSERT_EQ(force_chunk(kernel, t, first, now), nullptr) << "step " << first;
    ASSERT_EQ(plant_chunk(kernel, t, first, now), nullptr) << "step " << first;
  }
}

/// Writes trial next_trial() as the DDS logger does; returns what was written.
LoggerKernel::Written write_next(LoggerKernel& kernel) {
  LoggerKernel::Slot& slot = kernel.begin_write();
  LoggerKernel::Written written = kernel.prepare(slot);
  kernel.end_write(slot, written);
  return written;
}

TEST(LoggerKernel, WritesTheTrialsInOrderWhateverOrderTheirSamplesComeIn) {
  const Config config = short_paper();
  LoggerKernel kernel(config, 0, kSilence, t0);
  const Trial t0_trial = run(config, 0), t1 = run(config, 1);
  send_all(kernel, t1, t0 + 1s);  // trial 1 complete before trial 0 has begun
  EXPECT_EQ(kernel.poll(t0 + 1s).kind, Action::kWait) << "trial 0 comes first";
  EXPECT_FALSE(kernel.can_write());
  send_all(kernel, t0_trial, t0 + 2s, /*with_summary=*/false);
  EXPECT_EQ(kernel.poll(t0 + 2s).kind, Action::kWait) << "trial 0 has no summary yet";
  ASSERT_EQ(kernel.summary(t0_trial.summary, 0, t0 + 2s), nullptr);
  ASSERT_EQ(kernel.poll(t0 + 2s).kind, Action::kWrite);
  EXPECT_EQ(write_next(kernel).record->trial, 0);
  ASSERT_EQ(kernel.poll(t0 + 2s).kind, Action::kWrite);
  EXPECT_EQ(write_next(kernel).record->trial, 1);
  EXPECT_EQ(kernel.next_trial(), 2);
  EXPECT_EQ(kernel.report().trials_written, 2);
  EXPECT_TRUE(kernel.report().incomplete.empty());
  EXPECT_STREQ(plant_chunk(kernel, t0_trial, 0, t0 + 3s), "trial already written or given up");
}

TEST(LoggerKernel, AWholeTrialTakenAtOnceIsWhatItsChunksGive) {
  // mrlc_inprocess records through take_traces; the DDS logger through the chunks: the same record.
  const Config config = short_paper();
  const Trial t = run(config, 0);
  LoggerKernel by_chunks(config, 0, kSilence, t0), at_once(config, 0, kSilence, t0);
  send_all(by_chunks, t, t0);
  ASSERT_EQ(at_once.start(0, kSteps, t0), nullptr);
  ASSERT_EQ(at_once.profile(0, t.m, t0), nullptr);
  ASSERT_EQ(at_once.take_traces(t.record, t0), nullptr);
  EXPECT_STREQ(at_once.take_traces(t.record, t0), "duplicate step") << "a second time is a duplicate, used nowhere";
  ASSERT_EQ(at_once.summary(t.summary, 0, t0), nullptr);
  ASSERT_EQ(at_once.poll(t0).kind, Action::kWrite);
  const LoggerKernel::Written a = write_next(by_chunks), b = write_next(at_once);
  EXPECT_EQ(b.record->measured, a.record->measured);
  EXPECT_EQ(b.record->true_state, a.record->true_state);
  EXPECT_EQ(b.record->force_measured, a.record->force_measured);
  EXPECT_EQ(b.record->command, a.record->command);
  EXPECT_EQ(b.record->feedforward, a.record->feedforward);
  EXPECT_EQ(b.record->impedance_error, a.record->impedance_error);
  EXPECT_EQ(b.record->impedance_error, t.record.impedance_error) << "w_hat (48) as the learner computed it";
  EXPECT_EQ(b.mismatches, 0u);
  EXPECT_STREQ(at_once.take_traces(t.record, t0), "trial already written or given up");
}

TEST(LoggerKernel, WritesTheMeasuredRecordWithImpedanceErrorAndTheLearnersProfile) {
  const Config config = short_paper();
  Trial t = run(config, 2);
  LoggerKernel skip(config, 2, kSilence, t0);  // a resumed run at trial 2
  // The servo applied m_k(j) except at step 5, which the plant held (the step before's command).
  FeedforwardProfile published = t.m;
  t.record.feedforward[5] = t.m[4];
  t.record.feedforward[9] += Vec3(1e-3, 0, 0);  // and step 9's differs: a mismatch
  ASSERT_EQ(skip.start(2, kSteps, t0), nullptr);
  ASSERT_EQ(skip.profile(2, published, t0), nullptr);
  for (int first = 0; first <= kSteps; first += kChunk) {
    ASSERT_EQ(force_chunk(skip, t, first, t0), nullptr);
    ASSERT_EQ(plant_chunk(skip, t, first, t0, {5}), nullptr);
  }
  ASSERT_EQ(skip.summary(t.summary, 3, t0), nullptr);
  ASSERT_TRUE(skip.can_write());
  const LoggerKernel::Written w = write_next(skip);
  const TrialRecord& r = *w.record;
  EXPECT_EQ(r.trial, 2);
  EXPECT_EQ(r.measured, t.record.measured);
  EXPECT_EQ(r.command, t.record.command);
  EXPECT_EQ(r.feedforward, published) << "steps.csv gets the learner's m_k beside the applied u";
  EXPECT_EQ(w.mismatches, 1u) << "step 9 only: step 5 was held";
  EXPECT_EQ(w.deadline_misses, 3u);
  EXPECT_EQ(w.summary, t.summary);
  EXPECT_EQ(r.surface_height, draw_trial_conditions(config, r.desired.front(), 2).surface_height);
  Experiment experiment(config);
  TrialRecord expected = t.record;
  experiment.compute_impedance_error(expected);
  EXPECT_EQ(r.impedance_error, expected.impedance_error) << "w_hat (48) from the measured signals";
  EXPECT_EQ(skip.report().feedforward_mismatches, 1u);
  EXPECT_STREQ(skip.start(1, kSteps, t0), "trial already written or given up") << "resumed at 2: trial 1 is closed";
}

TEST(LoggerKernel, RefusesASummaryWithAnyNonFiniteFigureAndASecondProfile) {
  const Config config = short_paper();
  LoggerKernel kernel(config, 0, kSilence, t0);
  const Trial t = run(config, 0);
  for (double TrialSummary::*scalar : {&TrialSummary::f_max, &TrialSummary::p_bar}) {
    TrialSummary bad = t.summary;
    bad.*scalar = std::numeric_limits<double>::quiet_NaN();
    EXPECT_NE(kernel.summary(bad, 0, t0), nullptr);
  }
  TrialSummary bad = t.summary;
  bad.w_true_inf[2] = std::numeric_limits<double>::infinity();
  EXPECT_NE(kernel.summary(bad, 0, t0), nullptr);
  ASSERT_EQ(kernel.summary(t.summary, 0, t0), nullptr) << "none of them was taken for trial 0's";
  ASSERT_EQ(kernel.profile(0, t.m, t0), nullptr);
  FeedforwardProfile other = t.m;
  other[3] += Vec3::Constant(1.0);
  EXPECT_STREQ(kernel.profile(0, other, t0), "second profile for the trial");
  send_all_traces(kernel, t, t0);
  ASSERT_EQ(kernel.poll(t0).kind, Action::kWrite);
  EXPECT_EQ(write_next(kernel).record->feedforward, t.m) << "the first profile is the one recorded";
}

TEST(LoggerKernel, DropsDuplicatesAndReportsAConflictAsAnIntegrityError) {
  const Config config = short_paper();
  LoggerKernel kernel(config, 0, kSilence, t0);
  const Trial t = run(config, 0);
  ASSERT_EQ(force_chunk(kernel, t, 16, t0), nullptr);
  EXPECT_STREQ(force_chunk(kernel, t, 16, t0), describe(Verdict::kDuplicate));
  EXPECT_TRUE(kernel.integrity_error().empty()) << "a repeat is no conflict";
  ASSERT_EQ(kernel.summary(t.summary, 0, t0), nullptr);
  EXPECT_STREQ(kernel.summary(t.summary, 0, t0), "duplicate summary");
  EXPECT_TRUE(kernel.integrity_error().empty());
  EXPECT_STREQ(force_chunk(kernel, t, 16, t0, /*offset=*/1e-3), describe(Verdict::kConflict));
  EXPECT_EQ(kernel.integrity_error(), "force_trace: trial 0 step 16 differs from the sample already received");
  TrialSummary other = t.summary;
  other.p_bar += 1e-9;
  EXPECT_STREQ(kernel.summary(other, 0, t0), "conflicting summary");
  EXPECT_EQ(kernel.integrity_error().rfind("force_trace", 0), 0u) << "the first conflict is the one reported";
  const auto& counts = kernel.report().counts;
  EXPECT_EQ(counts[static_cast<std::size_t>(RecordedTopic::kForceTrace)].received, 3u);
  EXPECT_EQ(counts[static_cast<std::size_t>(RecordedTopic::kForceTrace)].rejected, 2u);
  EXPECT_EQ(counts[static_cast<std::size_t>(RecordedTopic::kSummary)].received, 3u);
  EXPECT_EQ(counts[static_cast<std::size_t>(RecordedTopic::kSummary)].rejected, 2u);
}

TEST(LoggerKernel, GivesATrialUpFiveSecondsAfterItsSummaryIfStillIncomplete) {
  const Config config = short_paper();
  LoggerKernel kernel(config, 0, kSilence, t0);
  const Trial t = run(config, 0);
  ASSERT_EQ(kernel.start(0, kSteps, t0), nullptr);
  for (int first = 0; first <= kSteps; first += kChunk) ASSERT_EQ(plant_chunk(kernel, t, first, t0), nullptr);
  ASSERT_EQ(force_chunk(kernel, t, 0, t0), nullptr);  // forces of steps 16..40 never come
  ASSERT_EQ(kernel.summary(t.summary, 0, t0 + 1s), nullptr);
  EXPECT_EQ(kernel.poll(t0 + 6s).kind, Action::kWait) << "5 s of grace after the summary";
  const Action a = kernel.poll(t0 + 6s + 1ms);
  ASSERT_EQ(a.kind, Action::kGaveUp);
  EXPECT_EQ(a.trial, 0);
  EXPECT_EQ(a.reason, "still incomplete 5 s after its summary; missing force 25 of 41");
  EXPECT_EQ(kernel.next_trial(), 1);
  ASSERT_EQ(kernel.report().incomplete.size(), 1u);
  EXPECT_EQ(kernel.report().incomplete[0].trial, 0);
  EXPECT_STREQ(force_chunk(kernel, t, 16, t0 + 7s), "trial already written or given up") << "never written in part";
  EXPECT_EQ(kernel.report().trials_written, 0);
}

TEST(LoggerKernel, GivesATrialUpWithoutItsSummaryFiveSecondsAfterALaterOne) {
  const Config config = short_paper();
  LoggerKernel kernel(config, 0, kSilence, t0);
  const Trial t0_trial = run(config, 0), t1 = run(config, 1);
  send_all(kernel, t0_trial, t0, /*with_summary=*/false);  // trial 0's summary is lost
  send_all(kernel, t1, t0 + 2s);
  EXPECT_EQ(kernel.poll(t0 + 7s).kind, Action::kWait);
  const Action a = kernel.poll(t0 + 7s + 1ms);
  ASSERT_EQ(a.kind, Action::kGaveUp);
  EXPECT_EQ(a.reason, "no summary 5 s after that of trial 1; missing the summary");
  ASSERT_EQ(kernel.poll(t0 + 7s + 1ms).kind, Action::kWrite) << "trial 1 is written after all";
  EXPECT_EQ(write_next(kernel).record->trial, 1);
}

TEST(LoggerKernel, GivesUpAfterTheSilenceLimitAndLeavesItsOwnPauseOut) {
  const Config config = short_paper();
  LoggerKernel kernel(config, 0, kSilence, t0);
  const Trial t = run(config, 0);
  ASSERT_EQ(kernel.start(0, kSteps, t0 + 1s), nullptr);
  EXPECT_EQ(kernel.poll(t0 + 31s).kind, Action::kWait);
  kernel.leave_out(20s);  // this process was stopped for 20 s: no one was silent
  EXPECT_EQ(kernel.poll(t0 + 51s).kind, Action::kWait);
  const Action a = kernel.poll(t0 + 51s + 1ms);
  ASSERT_EQ(a.kind, Action::kGaveUp);
  EXPECT_EQ(a.reason,
            "nothing received on any topic for 30 s; missing joint_state 41 of 41, force 41 of 41, plant_state 41 of "
            "41, servo_command 40 of 40, the summary");
  kernel.restart_silence(t0 + 100s);
  EXPECT_EQ(kernel.poll(t0 + 129s).kind, Action::kWait) << "the silence counts from restart_silence";
}

TEST(LoggerKernel, AnAbortedTrialIsGivenUpWithTheLearnersReason) {
  const Config config = short_paper();
  LoggerKernel kernel(config, 0, kSilence, t0);
  const Trial t = run(config, 0);
  ASSERT_EQ(kernel.start(0, kSteps, t0), nullptr);
  ASSERT_EQ(plant_chunk(kernel, t, 0, t0), nullptr);
  ASSERT_EQ(kernel.abort(0, "no samples for 30 s", t0 + 1s), nullptr);
  EXPECT_EQ(kernel.poll(t0 + 6s).kind, Action::kWait);
  const Action a = kernel.poll(t0 + 7s);
  ASSERT_EQ(a.kind, Action::kGaveUp);
  EXPECT_NE(a.reason.find("still incomplete 5 s after its ABORT"), std::string::npos) << a.reason;
  EXPECT_NE(a.reason.find("; aborted by the learner: no samples for 30 s"), std::string::npos) << a.reason;
  EXPECT_EQ(kernel.abort(0, "again", t0 + 8s), nullptr) << "an ABORT of a closed trial is no error";
}

TEST(LoggerKernel, ASecondStartBeginsTheRecordOver) {
  const Config config = short_paper();
  LoggerKernel kernel(config, 0, kSilence, t0);
  const Trial t = run(config, 0);
  bool restarted = true;
  ASSERT_EQ(kernel.start(0, kSteps, t0, &restarted), nullptr);
  EXPECT_FALSE(restarted);
  ASSERT_EQ(plant_chunk(kernel, t, 0, t0), nullptr);
  ASSERT_EQ(kernel.start(0, kSteps, t0, &restarted), nullptr);  // the learner was restarted
  EXPECT_TRUE(restarted);
  EXPECT_EQ(plant_chunk(kernel, t, 0, t0), nullptr) << "the first chunk again is no duplicate: the record restarted";
  EXPECT_STREQ(kernel.start(1, kSteps + 1, t0), "START with another number of steps");
}

TEST(LoggerKernel, RefusesTrialsBeyondTheRunAndWhenEverySlotIsBusy) {
  const Config config = short_paper(/*trials=*/8);
  LoggerKernel kernel(config, 0, kSilence, t0);
  EXPECT_STREQ(kernel.start(8, kSteps, t0), "trial beyond the configured trials");
  for (int k = 0; k < static_cast<int>(LoggerKernel::kSlots); ++k) ASSERT_EQ(kernel.start(k, kSteps, t0), nullptr);
  EXPECT_STREQ(kernel.start(4, kSteps, t0), "too many trials in flight");
  EXPECT_STREQ(kernel.refused(RecordedTopic::kPlantTrace, "chunk of another robot"), "chunk of another robot");
  const auto& control = kernel.report().counts[static_cast<std::size_t>(RecordedTopic::kControl)];
  EXPECT_EQ(control.received, 6u);
  EXPECT_EQ(control.rejected, 2u);
  EXPECT_EQ(kernel.report().counts[static_cast<std::size_t>(RecordedTopic::kPlantTrace)].rejected, 1u);
  FeedforwardProfile bad(kSteps, Vec3::Zero());
  bad[3][2] = std::nan("");
  EXPECT_STREQ(kernel.profile(0, bad, t0), "a non-finite value (nan or inf)") << "checked before it is kept";
  EXPECT_STREQ(kernel.profile(0, FeedforwardProfile(kSteps - 1, Vec3::Zero()), t0), "profile of the wrong length");
}

TEST(LoggerKernel, AtAStopWritesWhatIsCompleteAndReportsTheTrialsInFlight) {
  const Config config = short_paper();
  LoggerKernel kernel(config, 0, kSilence, t0);
  const Trial t0_trial = run(config, 0), t1 = run(config, 1), t2 = run(config, 2), t3 = run(config, 3);
  send_all(kernel, t0_trial, t0);
  ASSERT_EQ(kernel.start(1, kSteps, t0), nullptr);
  ASSERT_EQ(plant_chunk(kernel, t1, 0, t0), nullptr);  // trial 1 incomplete
  send_all(kernel, t2, t0);                            // trial 2 complete
  ASSERT_EQ(kernel.start(3, kSteps, t0), nullptr);     // trial 3 just started
  ASSERT_EQ(kernel.summary(t3.summary, 0, t0), nullptr);
  const auto drain_until = t0 + 800ms;
  ASSERT_EQ(kernel.poll_at_stop(t0, drain_until).kind, Action::kWrite);
  write_next(kernel);
  const Action gave_up = kernel.poll_at_stop(t0, drain_until);
  ASSERT_EQ(gave_up.kind, Action::kGaveUp) << "trial 1 stands before the complete trial 2";
  EXPECT_EQ(gave_up.reason.rfind("incomplete when the logger stopped, with a later trial complete", 0), 0u);
  ASSERT_EQ(kernel.poll_at_stop(t0, drain_until).kind, Action::kWrite);
  EXPECT_EQ(write_next(kernel).record->trial, 2);
  EXPECT_EQ(kernel.poll_at_stop(t0, drain_until).kind, Action::kWait) << "trial 3 has its summary: drain a moment";
  EXPECT_EQ(kernel.poll_at_stop(drain_until, drain_until).kind, Action::kDone);
  const auto closed = kernel.close_in_flight();
  ASSERT_EQ(closed.size(), 1u);
  EXPECT_EQ(closed[0].trial, 3);
  EXPECT_EQ(closed[0].reason.rfind("in flight when the logger stopped; missing joint_state 41 of 41", 0), 0u)
      << closed[0].reason;
  EXPECT_EQ(kernel.report().trials_written, 2);
  ASSERT_EQ(kernel.report().incomplete.size(), 2u);
  EXPECT_EQ(kernel.report().incomplete[0].trial, 1);
  EXPECT_EQ(kernel.report().incomplete[1].trial, 3);
}

}  // namespace
}  // namespace mrlc
