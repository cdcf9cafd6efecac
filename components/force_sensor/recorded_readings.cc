#include "recorded_readings.h"

#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <mrlc_idl/mrlcPubSubTypes.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

#include "mrlc/dds/topics.h"
#include "mrlc/dds/trace.h"
#include "mrlc/mcap/reader.h"

namespace mrlc::force_replay {

namespace {

using Key = std::pair<int, int>;  // trial, first step of the chunk
constexpr int kChunk = dds::kTraceChunkSteps;

/// One chunk as recorded: 3 values a step, and the message it came in (its rank on its channel, from 1).
struct Chunk {
  std::vector<double> values;
  std::uint64_t message = 0;
  int rows() const { return static_cast<int>(values.size() / kJoints); }
};

/// dds::topic_name's scheme, "mrlc/robot<R>/<leaf>", without linking the participant's library.
std::string topic_of(std::uint32_t robot_id, std::string_view leaf) {
  return "mrlc/robot" + std::to_string(robot_id) + "/" + std::string(leaf);
}

std::string steps_text(int first, int last) {
  return first == last ? "step " + std::to_string(first)
                       : "steps " + std::to_string(first) + "-" + std::to_string(last);
}

/// The channels of `topic` in the file, each checked to carry `type_name` as CDR; empty if there is none.
std::vector<std::uint16_t> channels_of(const mcap::Summary& summary, const std::string& path, const std::string& topic,
                                       const std::string& type_name) {
  std::vector<std::uint16_t> ids;
  for (const auto& [id, channel] : summary.channels) {
    if (channel.topic != topic) continue;
    const auto schema = summary.schemas.find(channel.schema_id);
    const std::string schema_name = schema == summary.schemas.end() ? "" : schema->second.name;
    if (schema_name != type_name)
      throw RecordingError(path + ": channel " + topic + " has " +
                           (schema_name.empty() ? std::string("no schema") : "schema '" + schema_name + "'") +
                           ", not " + type_name);
    if (channel.message_encoding != "cdr")
      throw RecordingError(path + ": channel " + topic + " holds '" + channel.message_encoding + "' messages, not cdr");
    ids.push_back(id);
  }
  return ids;
}

/// Decodes one message with the generated type support; false if it is not a sample of the type.
template <class PubSubT>
bool decode(const mcap::MessageView& m, typename PubSubT::type& sample) {
  PubSubT type;
  if (m.size < 4 || m.size > type.m_typeSize) return false;  // no CDR sample of the type is that long
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(m.size));
  std::memcpy(payload.data, m.data, m.size);
  payload.length = static_cast<std::uint32_t>(m.size);
  try {
    return type.deserialize(&payload, &sample);
  } catch (const eprosima::fastcdr::exception::Exception&) {  // e.g. an unknown encapsulation
    return false;
  }
}

/// What a message of a trace channel must satisfy before its chunk is kept: robot, trial, first step and
/// rows in range, 3 values a step; nullptr, or why not.
const char* range_error(std::uint32_t robot_id, std::uint32_t trial, std::uint32_t step, std::size_t values,
                        std::uint32_t own_robot) {
  if (robot_id != own_robot) return "a chunk of another robot";
  if (trial > static_cast<std::uint32_t>(INT_MAX)) return "trial out of range";
  if (step % msg::TRACE_CHUNK_STEPS != 0) return "the chunk does not start at a multiple of TRACE_CHUNK_STEPS";
  if (values == 0 || values % kJoints != 0 || values > static_cast<std::size_t>(kChunk) * kJoints)
    return "not 1-128 steps of 3 values";
  if (step + values / kJoints > msg::MAX_TRIAL_STEPS + 1) return "steps beyond MAX_TRIAL_STEPS";
  return nullptr;
}

/// Keeps one chunk, once: a repeat must be the same values, bit for bit (a sample received twice).
void keep(std::map<Key, Chunk>& chunks, const Key& key, Chunk chunk, const std::string& path,
          const std::string& topic) {
  const auto [at, inserted] = chunks.emplace(key, chunk);
  if (inserted) return;
  const Chunk& first = at->second;
  if (first.values.size() == chunk.values.size() &&
      std::memcmp(first.values.data(), chunk.values.data(), chunk.values.size() * sizeof(double)) == 0)
    return;
  throw RecordingError(path + ": trial " + std::to_string(key.first) + ", " +
                       steps_text(key.second, key.second + std::max(first.rows(), chunk.rows()) - 1) + " of " + topic +
                       " recorded twice with different values (messages " + std::to_string(first.message) + " and " +
                       std::to_string(chunk.message) + ")");
}

/// What one recorded trial holds: "of 721 steps", or the steps it has ("with steps 0-255 and 384-720 only").
std::string describe_trial(const std::map<Key, Chunk>& chunks, int trial, int steps) {
  std::vector<std::pair<int, int>> ranges;  // contiguous steps present
  bool whole_chunks = true;                 // every chunk but the last full
  int expected = 0, last_rows = 0;
  for (auto it = chunks.lower_bound({trial, 0}); it != chunks.end() && it->first.first == trial; ++it) {
    const int first = it->first.second, rows = it->second.rows();
    if (first != expected || last_rows % kChunk != 0) whole_chunks = false;
    if (!ranges.empty() && ranges.back().second + 1 >= first)
      ranges.back().second = std::max(ranges.back().second, first + rows - 1);
    else
      ranges.emplace_back(first, first + rows - 1);
    expected = first + kChunk;
    last_rows = rows;
  }
  const int length = ranges.empty() ? 0 : ranges.back().second + 1;
  // Its length is known if it ends with a short chunk (a trial of N + 1 steps does, unless N + 1 is a multiple
  // of 128); a trial of full chunks is told by the steps it has, unless they are the run's N + 1.
  if (whole_chunks && ranges.size() == 1 && ranges[0].first == 0 && (last_rows < kChunk || length == steps + 1))
    return "of " + std::to_string(length) + " steps";
  std::string text = "with ";
  for (std::size_t r = 0; r < ranges.size(); ++r) {
    if (r > 0) text += r + 1 == ranges.size() ? " and " : ", ";
    text += r == 0 ? steps_text(ranges[r].first, ranges[r].second)
                   : std::to_string(ranges[r].first) +
                         (ranges[r].second > ranges[r].first ? "-" + std::to_string(ranges[r].second) : "");
  }
  return text + " only";
}

/// "trials 0-4 of 721 steps, trial 5 with steps 0-127 only": consecutive trials alike told once.
std::string describe(const std::map<Key, Chunk>& chunks, int steps) {
  std::vector<std::pair<std::pair<int, int>, std::string>> groups;  // {first, last trial}, description
  for (auto it = chunks.begin(); it != chunks.end();) {
    const int trial = it->first.first;
    std::string what = describe_trial(chunks, trial, steps);
    if (!groups.empty() && groups.back().first.second + 1 == trial && groups.back().second == what)
      groups.back().first.second = trial;
    else
      groups.push_back({{trial, trial}, std::move(what)});
    if (trial == INT_MAX) break;
    it = chunks.lower_bound({trial + 1, 0});
  }
  constexpr std::size_t kShown = 6;
  std::string text;
  for (std::size_t g = 0; g < groups.size() && g < kShown; ++g) {
    const auto& [trials, what] = groups[g];
    if (g > 0) text += ", ";
    text += trials.first == trials.second
                ? "trial " + std::to_string(trials.first)
                : "trials " + std::to_string(trials.first) + "-" + std::to_string(trials.second);
    text += " " + what;
  }
  if (groups.size() > kShown) text += ", and " + std::to_string(groups.size() - kShown) + " more groups of trials";
  return text;
}

/// Whether trial k is all there for N = steps: chunks at 0, 128, ... up to N, each of the steps it should
/// hold, and nothing beyond.
bool complete(const std::map<Key, Chunk>& chunks, int trial, int steps) {
  int count = 0;
  for (auto it = chunks.lower_bound({trial, 0}); it != chunks.end() && it->first.first == trial; ++it) {
    const int first = it->first.second;
    if (first > steps || it->second.rows() != dds::chunk_states(first, steps)) return false;
    ++count;
  }
  return count == (steps + kChunk) / kChunk;  // the chunks of steps 0..N
}

}  // namespace

RecordedRun RecordedRun::load(const std::string& path, const Needs& needs) {
  if (needs.trials < 1 || needs.steps < 1 || needs.steps > static_cast<int>(msg::MAX_TRIAL_STEPS))
    throw std::invalid_argument("RecordedRun::load: a run of no trial or steps");
  RecordedRun run;
  run.path_ = path;
  run.needs_ = needs;

  mcap::RecordingReader reader;  // closed, or cut short by a crash (read up to the cut)
  reader.open(path);             // throws, naming the file, if it is not MCAP
  const std::string force_topic = topic_of(needs.robot_id, dds::topics::kForceTrace.leaf);
  const std::string plant_topic = topic_of(needs.robot_id, dds::topics::kPlantTrace.leaf);
  msg::ForceTracePubSubType force_type;
  msg::PlantTracePubSubType plant_type;
  const auto force_channels = channels_of(reader.summary(), path, force_topic, force_type.getName());
  const auto plant_channels = channels_of(reader.summary(), path, plant_topic, plant_type.getName());
  if (force_channels.empty()) {
    std::string others;
    for (const auto& [id, channel] : reader.summary().channels)
      if (channel.topic.size() >= 12 && channel.topic.compare(channel.topic.size() - 12, 12, "/force_trace") == 0)
        others += (others.empty() ? "" : ", ") + channel.topic;
    throw RecordingError(path + ": no channel " + force_topic +
                         (others.empty() ? " (and no force_trace of any robot)" : " (it holds " + others + ")"));
  }
  run.has_plant_trace_ = !plant_channels.empty();
  auto is_in = [](const std::vector<std::uint16_t>& ids, std::uint16_t id) {
    return std::find(ids.begin(), ids.end(), id) != ids.end();
  };

  std::map<Key, Chunk> forces, plant_forces;
  std::uint64_t force_messages = 0, plant_messages = 0;
  std::string plant_shape_error;
  msg::ForceTrace force_chunk;
  msg::PlantTrace plant_chunk;
  reader.for_each_message([&](const mcap::MessageView& m) {
    const bool force = is_in(force_channels, m.fields.channel_id);
    if (!force && !is_in(plant_channels, m.fields.channel_id)) return true;
    const std::string& topic = force ? force_topic : plant_topic;
    const std::uint64_t rank = force ? ++force_messages : ++plant_messages;
    const std::string message = path + ": message " + std::to_string(rank) + " of " + topic;
    if (force ? !decode<msg::ForceTracePubSubType>(m, force_chunk) : !decode<msg::PlantTracePubSubType>(m, plant_chunk))
      throw RecordingError(message + " (" + std::to_string(m.size) + " bytes) does not decode as " +
                           (force ? force_type.getName() : plant_type.getName()));
    const std::uint32_t robot = force ? force_chunk.robot_id() : plant_chunk.robot_id();
    const std::uint32_t trial = force ? force_chunk.trial() : plant_chunk.trial();
    const std::uint32_t step = force ? force_chunk.step() : plant_chunk.step();
    Chunk chunk{force ? force_chunk.force() : plant_chunk.force_true(), rank};
    const std::string where = message + " (trial " + std::to_string(trial) + ", step " + std::to_string(step) + ")";
    if (const char* why = range_error(robot, trial, step, chunk.values.size(), needs.robot_id))
      throw RecordingError(where + ": " + why);
    for (std::size_t i = 0; i < chunk.values.size(); ++i)
      if (!std::isfinite(chunk.values[i]))
        throw RecordingError(where + ": a non-finite " + (force ? "force" : "true force") + " (" +
                             std::to_string(chunk.values[i]) + ") at step " + std::to_string(step + i / kJoints));
    // A plant chunk of the trials used must fit the run's N; told after the force trace's coverage, which
    // says more of a recording of another N.
    if (!force && static_cast<int>(trial) < needs.trials && plant_shape_error.empty())
      if (const char* why = dds::shape_error(plant_chunk, needs.steps)) plant_shape_error = where + ": " + why;
    keep(force ? forces : plant_forces, {static_cast<int>(trial), static_cast<int>(step)}, std::move(chunk), path,
         topic);
    return true;
  });

  const std::string needed = std::to_string(needs.trials) + (needs.trials == 1 ? " trial" : " trials") + " of " +
                             std::to_string(needs.steps + 1) + " steps (N = " + std::to_string(needs.steps) + ")";
  if (forces.empty()) throw RecordingError(path + " holds no message on " + force_topic + "; this run needs " + needed);
  for (int k = 0; k < needs.trials; ++k)
    if (!complete(forces, k, needs.steps))
      throw RecordingError(path + " holds " + describe(forces, needs.steps) + "; this run needs " + needed);
  if (!plant_shape_error.empty()) throw RecordingError(plant_shape_error);

  const auto rows = static_cast<std::size_t>(needs.trials) * static_cast<std::size_t>(needs.steps + 1);
  run.measured_.resize(rows);
  for (const auto& [key, chunk] : forces) {
    if (key.first >= needs.trials) break;
    for (int r = 0; r < chunk.rows(); ++r)
      run.measured_[run.index(key.first, key.second + r)] = Vec3::Map(chunk.values.data() + kJoints * r);
  }
  if (run.has_plant_trace_) {
    run.true_force_.resize(rows);
    run.has_true_force_.assign(rows, 0);
    std::size_t recorded = 0;
    for (const auto& [key, chunk] : plant_forces) {
      if (key.first >= needs.trials) break;
      for (int r = 0; r < chunk.rows(); ++r) {
        const std::size_t i = run.index(key.first, key.second + r);
        run.true_force_[i] = Vec3::Map(chunk.values.data() + kJoints * r);
        run.has_true_force_[i] = 1;
        ++recorded;
      }
    }
    if (recorded < rows)
      run.note_ = path + ": " + plant_topic + " lacks the true force of " + std::to_string(rows - recorded) + " of " +
                  std::to_string(rows) + " steps; those are not compared";
  } else {
    run.note_ = path + " has no " + plant_topic + ": the true forces are not compared";
  }
  const int beyond = forces.rbegin()->first.first + 1 - needs.trials;
  if (beyond > 0 && run.note_.empty())
    run.note_ = path + ": trials " + std::to_string(needs.trials) + "-" + std::to_string(forces.rbegin()->first.first) +
                " recorded too, not needed";
  return run;
}

const Vec3* RecordedRun::true_force(int k, int j) const {
  if (!has_plant_trace_) return nullptr;
  const std::size_t i = index(k, j);
  return has_true_force_[i] ? &true_force_[i] : nullptr;
}

RecordedReadings::RecordedReadings(std::shared_ptr<const RecordedRun> run)
    : run_(std::move(run)),
      seen_(std::make_shared<std::vector<std::uint8_t>>(static_cast<std::size_t>(run_->trials()) *
                                                        static_cast<std::size_t>(run_->steps() + 1))),
      difference_(std::make_shared<std::vector<double>>(seen_->size())),
      outside_(std::make_shared<std::uint64_t>(0)) {}

Vec3 RecordedReadings::measure(const Vec3& f_true, int k, int j) {
  if (k < 0 || k >= run_->trials() || j < 0 || j > run_->steps()) {
    if (!(*outside_)++)  // once: a trial of them would be N + 1 lines
      spdlog::error("{}: no recorded reading of trial {}, step {} (loaded for trials 0-{} of N = {}): NaN",
                    run_->path(), k, j, run_->trials() - 1, run_->steps());
    return Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  const std::size_t i =
      static_cast<std::size_t>(k) * static_cast<std::size_t>(run_->steps() + 1) + static_cast<std::size_t>(j);
  if (const Vec3* recorded = run_->true_force(k, j)) {
    const bool same = *recorded == f_true;
    (*seen_)[i] = same ? 1 : 2;
    (*difference_)[i] = same ? 0.0 : (f_true - *recorded).cwiseAbs().maxCoeff();
  } else {
    (*seen_)[i] = 3;
  }
  return run_->measured(k, j);
}

Comparison RecordedReadings::comparison() const {
  Comparison c;
  c.outside = *outside_;
  const auto per_trial = static_cast<std::size_t>(run_->steps() + 1);
  for (std::size_t i = 0; i < seen_->size(); ++i) {
    const std::uint8_t s = (*seen_)[i];
    if (s == 0) continue;
    ++c.steps;
    if (s == 3) ++c.not_compared;
    if (s != 2) continue;
    if (c.differing++ == 0) {
      c.first_trial = static_cast<int>(i / per_trial);
      c.first_step = static_cast<int>(i % per_trial);
    }
    c.largest_difference = std::max(c.largest_difference, (*difference_)[i]);
  }
  return c;
}

std::string RecordedReadings::summary() const {
  const Comparison c = comparison();
  std::ostringstream out;
  out << "readings replayed from " << run_->path() << " at " << c.steps << " steps: ";
  if (!run_->has_plant_trace()) {
    out << "the file has no plant_trace, the true forces not compared";
    return out.str();
  }
  out << "the true force differed from the recording's at " << c.differing << " of " << c.steps - c.not_compared
      << " steps compared";
  if (c.not_compared > 0) out << " (" << c.not_compared << " without a recorded true force)";
  if (c.differing > 0)
    out << ", first at trial " << c.first_trial << ", step " << c.first_step << ", by up to " << c.largest_difference
        << " N: the readings belong to another motion";
  else
    out << ": the same motion";
  if (c.outside > 0) out << "; " << c.outside << " readings asked for outside the recording (given NaN)";
  return out.str();
}

}  // namespace mrlc::force_replay
