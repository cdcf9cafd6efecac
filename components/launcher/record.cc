#include "record.h"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <system_error>

namespace mrlc::launch {

namespace fs = std::filesystem;

std::string iso_utc(WallTime time) {
  const auto since_epoch = std::chrono::duration_cast<std::chrono::milliseconds>(time.time_since_epoch()).count();
  const std::time_t seconds = static_cast<std::time_t>(since_epoch / 1000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[48];
  const std::size_t n = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(text + n, sizeof text - n, ".%03dZ", static_cast<int>(since_epoch % 1000));
  return text;
}

const char* outcome_name(Outcome outcome) {
  switch (outcome) {
    case Outcome::kRunning:
      return "running";
    case Outcome::kComplete:
      return "complete";
    case Outcome::kInterrupted:
      return "interrupted";
    case Outcome::kFailed:
      return "failed";
  }
  return "unknown";
}

std::string signal_name(int signal) {
  const char* abbreviation = sigabbrev_np(signal);
  return abbreviation == nullptr ? "SIG" + std::to_string(signal) : std::string("SIG") + abbreviation;
}

std::string status_text(const RoleRun& role) {
  if (!role.started) return "not started";
  if (role.running) return "running";
  if (role.exit_status) return "exit status " + std::to_string(*role.exit_status);
  if (role.signal) return "killed by signal " + std::to_string(*role.signal) + " (" + signal_name(*role.signal) + ")";
  return "unknown";
}

bool ended_cleanly(const RoleRun& role, Outcome outcome) {
  if (!role.started) return true;
  if (role.running) return false;
  if (role.exit_status) return *role.exit_status == 0;
  if (!role.signal || !role.stopped_by_launcher || role.kill_sent) return false;
  return *role.signal == SIGTERM || (outcome == Outcome::kInterrupted && *role.signal == SIGINT);
}

namespace {

void emit_optional_time(YAML::Emitter& out, const char* key, bool present, WallTime time) {
  out << YAML::Key << key << YAML::Value;
  if (present)
    out << iso_utc(time);
  else
    out << YAML::Null;
}

}  // namespace

std::string format_launch_record(const LaunchInfo& info, const RunState& state, const std::vector<RoleRun>& roles) {
  YAML::Emitter out;
  out << YAML::Comment("written by mrlc_launch: the processes of this run, how each ended, and why the run stopped");
  out << YAML::BeginMap;
  out << YAML::Key << "launcher" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "program" << YAML::Value << "mrlc_launch";
  out << YAML::Key << "version" << YAML::Value << info.version;
  out << YAML::EndMap;
  out << YAML::Key << "deployment" << YAML::Value << info.deployment;
  out << YAML::Key << "command_line" << YAML::Value << YAML::Flow << info.command_line;
  out << YAML::Key << "working_directory" << YAML::Value << info.working_directory;
  out << YAML::Key << "run_directory" << YAML::Value << info.run_directory;
  if (!info.discovery.empty()) out << YAML::Key << "discovery" << YAML::Value << info.discovery;
  if (!info.transport.empty()) out << YAML::Key << "transport" << YAML::Value << info.transport;
  if (!info.network.empty()) out << YAML::Key << "network" << YAML::Value << info.network;
  if (!info.security.empty()) out << YAML::Key << "security" << YAML::Value << info.security;
  out << YAML::Key << "stop_timeout_s" << YAML::Value << info.stop_timeout_s;
  out << YAML::Key << "started" << YAML::Value << iso_utc(info.started);
  emit_optional_time(out, "ended", state.ended.has_value(), state.ended.value_or(WallTime{}));
  out << YAML::Key << "outcome" << YAML::Value << outcome_name(state.outcome);
  out << YAML::Key << "reason" << YAML::Value << state.reason;
  out << YAML::Key << "exit_status" << YAML::Value;
  if (state.exit_status)
    out << *state.exit_status;
  else
    out << YAML::Null;
  out << YAML::Key << "problems" << YAML::Value;
  if (state.problems.empty()) out << YAML::Flow;
  out << YAML::BeginSeq;
  for (const auto& problem : state.problems) out << problem;
  out << YAML::EndSeq;

  out << YAML::Key << "roles" << YAML::Value << YAML::BeginMap;
  for (const auto& role : roles) {
    out << YAML::Key << role.plan.name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "command" << YAML::Value << role.plan.command.string();
    out << YAML::Key << "argv" << YAML::Value << YAML::Flow << role.plan.argv;
    out << YAML::Key << "host" << YAML::Value << role.plan.host;
    if (!role.plan.environment.empty())
      out << YAML::Key << "environment" << YAML::Value << YAML::Flow << role.plan.environment;
    out << YAML::Key << "required" << YAML::Value << role.plan.required;
    out << YAML::Key << "finishes_run" << YAML::Value << role.plan.finishes_run;
    out << YAML::Key << "pid" << YAML::Value;
    if (role.started)
      out << role.pid;
    else
      out << YAML::Null;
    emit_optional_time(out, "started", role.started, role.start_time);
    emit_optional_time(out, "ended", role.started && !role.running, role.end_time);
    out << YAML::Key << "status" << YAML::Value << status_text(role);
    out << YAML::Key << "exit_status" << YAML::Value;
    if (role.exit_status)
      out << *role.exit_status;
    else
      out << YAML::Null;
    out << YAML::Key << "signal" << YAML::Value;
    if (role.signal)
      out << *role.signal;
    else
      out << YAML::Null;
    out << YAML::Key << "stopped_by" << YAML::Value;
    if (role.started && !role.running)
      out << (role.stopped_by_launcher ? "launcher" : "self");
    else
      out << YAML::Null;
    out << YAML::Key << "peak_rss_mb" << YAML::Value;
    if (role.peak_rss_kb)
      out << static_cast<double>(*role.peak_rss_kb) / 1024.0;
    else
      out << YAML::Null;
    if (!role.start_error.empty()) out << YAML::Key << "start_error" << YAML::Value << role.start_error;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  out << YAML::EndMap;
  if (!out.good()) throw std::runtime_error("cannot emit launch.yaml: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

void write_file_atomically(const fs::path& path, const std::string& text) {
  const fs::path temporary = path.string() + ".tmp";
  std::FILE* file = std::fopen(temporary.c_str(), "w");
  if (file == nullptr)
    throw std::runtime_error("cannot open " + temporary.string() + " for writing: " + std::strerror(errno));
  const bool written = std::fwrite(text.data(), 1, text.size(), file) == text.size();
  const bool closed = std::fclose(file) == 0;
  if (!written || !closed) {
    std::remove(temporary.c_str());
    throw std::runtime_error("cannot write " + temporary.string());
  }
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error)
    throw std::runtime_error("cannot rename " + temporary.string() + " to " + path.string() + ": " + error.message());
}

}  // namespace mrlc::launch
