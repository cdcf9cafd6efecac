#include "supervisor.h"

#include <fcntl.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <exception>
#include <utility>

#include "proc_state.h"
#include "record.h"

namespace mrlc::launch {

namespace {

constexpr std::chrono::seconds kGiveUpAfterKill{5};

std::string join(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& word : words) out += (out.empty() ? "" : " ") + word;
  return out;
}

double seconds_between(SteadyTime from, SteadyTime to) { return std::chrono::duration<double>(to - from).count(); }

void set_nonblocking(int fd) {
  const int flags = fcntl(fd, F_GETFL);
  if (flags >= 0) fcntl(fd, F_SETFL, flags | O_NONBLOCK);
}

}  // namespace

struct Supervisor::Pipes {
  Pipes(const std::string& role, const LineSink& sink, spdlog::level::level_enum print_level)
      : output(std::make_shared<RoleOutput>(role, sink, print_level)),
        out(Stream::kOut, [o = output](Stream s, std::string_view line) { o->line(s, line); }),
        err(Stream::kErr, [o = output](Stream s, std::string_view line) { o->line(s, line); }) {}
  int out_fd = -1, err_fd = -1;
  std::shared_ptr<RoleOutput> output;
  LineSplitter out, err;
};

Supervisor::Supervisor(std::vector<RolePlan> plans, SupervisorOptions options, SignalChannel& signals, LineSink sink)
    : options_(std::move(options)), signals_(signals), sink_(std::move(sink)) {
  for (auto& plan : plans) {
    RoleRun role;
    role.plan = std::move(plan);
    pipes_.push_back(std::make_unique<Pipes>(role.plan.name, sink_, options_.print_level));
    roles_.push_back(std::move(role));
  }
  next_watch_.resize(roles_.size());
}

Supervisor::~Supervisor() {
  for (auto& role : roles_) {
    if (!role.running) continue;
    kill(role.pid, SIGKILL);
    int status = 0;
    for (int attempt = 0; attempt < 100 && waitpid(role.pid, &status, WNOHANG) == 0; ++attempt) usleep(10000);
  }
  for (std::size_t i = 0; i < roles_.size(); ++i) close_pipes(i);
}

std::string Supervisor::describe_role(const RoleRun& role) const {
  return "role " + role.plan.name + " (pid " + std::to_string(role.pid) + ", " + role.plan.command.string() + ")";
}

int Supervisor::run() {
  write_record();
  for (std::size_t i = 0; i < roles_.size(); ++i) {
    service_signals();
    if (stopping_) break;  // interrupted while starting: the rest never start
    start_role(i);
  }
  write_record();

  std::vector<pollfd> fds;
  std::vector<std::pair<std::size_t, Stream>> owners;
  for (;;) {
    service_signals();
    reap();
    if (!any_running()) break;

    const SteadyTime now = std::chrono::steady_clock::now();
    watch_roles(now);
    if (kill_deadline_ && now >= *kill_deadline_) {
      kill_deadline_.reset();
      kill_all(fmt::format("was still running {:g} s after SIGTERM", options_.stop_timeout_s));
    }
    if (give_up_deadline_ && now >= *give_up_deadline_) {
      for (const auto& role : roles_)
        if (role.running) spdlog::error("{} did not end after SIGKILL; giving up on it", describe_role(role));
      break;
    }
    int timeout_ms = -1;
    for (const auto& deadline : {kill_deadline_, give_up_deadline_, next_watch()}) {
      if (!deadline) continue;
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(*deadline - now).count() + 1;
      const int ms = static_cast<int>(std::max<long long>(0, left));
      timeout_ms = timeout_ms < 0 ? ms : std::min(timeout_ms, ms);
    }

    fds.clear();
    owners.clear();
    fds.push_back({signals_.fd(), POLLIN, 0});
    owners.emplace_back(0, Stream::kOut);  // unused for the signalfd
    for (std::size_t i = 0; i < roles_.size(); ++i) {
      if (pipes_[i]->out_fd >= 0) {
        fds.push_back({pipes_[i]->out_fd, POLLIN, 0});
        owners.emplace_back(i, Stream::kOut);
      }
      if (pipes_[i]->err_fd >= 0) {
        fds.push_back({pipes_[i]->err_fd, POLLIN, 0});
        owners.emplace_back(i, Stream::kErr);
      }
    }
    const int ready = poll(fds.data(), fds.size(), timeout_ms);
    if (ready < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("poll: ") + std::strerror(errno));
    }
    for (std::size_t k = 1; k < fds.size(); ++k)
      if (fds[k].revents != 0) read_pipe(owners[k].first, owners[k].second, false);
  }
  finish();
  return state_.exit_status.value_or(1);
}

void Supervisor::start_role(std::size_t index) {
  RoleRun& role = roles_[index];
  Pipes& pipes = *pipes_[index];
  if (!options_.log_directory.empty()) pipes.output->open_file(options_.log_directory / (role.plan.name + ".log"));
  int out[2] = {-1, -1}, err[2] = {-1, -1};
  std::string error, exec_error;
  pid_t pid = -1;
  if (pipe2(out, O_CLOEXEC) != 0 || pipe2(err, O_CLOEXEC) != 0) {
    error = std::string("pipe: ") + std::strerror(errno);
  } else {
    pid = spawn_process(role.plan.argv, out[1], err[1], error, exec_error, role.plan.environment);
  }
  for (int fd : {out[1], err[1]})
    if (fd >= 0) close(fd);
  role.start_time = std::chrono::system_clock::now();
  role.start_steady = std::chrono::steady_clock::now();
  next_watch_[index] = role.start_steady;
  if (pid < 0) {
    for (int fd : {out[0], err[0]})
      if (fd >= 0) close(fd);
    role.start_error = error;
    spdlog::error("role {}: cannot start {}: {}; stopping the run", role.plan.name, role.plan.command.string(), error);
    if (state_.outcome == Outcome::kRunning) {
      state_.outcome = Outcome::kFailed;
      state_.reason = "role " + role.plan.name + " could not start: " + error;
    }
    begin_stop();
    return;
  }
  set_nonblocking(out[0]);
  set_nonblocking(err[0]);
  pipes.out_fd = out[0];
  pipes.err_fd = err[0];
  role.pid = pid;
  role.started = true;
  role.running = true;
  if (!exec_error.empty()) {
    role.start_error = "cannot execute " + role.plan.command.string() + ": " + exec_error;
    spdlog::error("role {}: {}", role.plan.name, role.start_error);
  } else {
    spdlog::info("started role {} (pid {}): {}", role.plan.name, pid, role.plan.command.string());
    spdlog::debug("role {} argv: {}", role.plan.name, join(role.plan.argv));
    if (!role.plan.environment.empty())
      spdlog::debug("role {} environment: {}", role.plan.name, join(role.plan.environment));
  }
}

void Supervisor::service_signals() {
  for (int signal : signals_.take())
    if (signal != SIGCHLD) on_signal(signal);
}

void Supervisor::on_signal(int signal) {
  const std::string name = signal_name(signal);
  if (!stopping_) {
    spdlog::warn("received {}: stopping every role (SIGTERM, SIGKILL after {:g} s; {} again kills them at once)", name,
                 options_.stop_timeout_s, name);
    state_.outcome = Outcome::kInterrupted;
    state_.reason = "received " + name + " at " + iso_utc(std::chrono::system_clock::now());
    begin_stop();
    write_record();
    return;
  }
  if (!any_running()) return;
  spdlog::warn("received {} while stopping: killing every role now (SIGKILL)", name);
  kill_all("");
}

void Supervisor::reap() {
  for (;;) {
    int status = 0;
    struct rusage usage {};
    const pid_t pid = wait4(-1, &status, WNOHANG, &usage);  // wait4: also the child's peak memory
    if (pid == 0) return;
    if (pid < 0) {
      if (errno == EINTR) continue;
      return;  // ECHILD: no children left
    }
    for (std::size_t i = 0; i < roles_.size(); ++i)
      if (roles_[i].running && roles_[i].pid == pid) on_end(i, status, usage.ru_maxrss);
  }
}

void Supervisor::on_end(std::size_t index, int wait_status, long peak_rss_kb) {
  RoleRun& role = roles_[index];
  role.running = false;
  role.peak_rss_kb = peak_rss_kb;
  role.end_time = std::chrono::system_clock::now();
  role.end_steady = std::chrono::steady_clock::now();
  if (WIFEXITED(wait_status))
    role.exit_status = WEXITSTATUS(wait_status);
  else if (WIFSIGNALED(wait_status))
    role.signal = WTERMSIG(wait_status);
  role.stopped_by_launcher = role.term_sent || role.kill_sent;
  // Its last words first, then the news of its end.
  read_pipe(index, Stream::kOut, true);
  read_pipe(index, Stream::kErr, true);

  const std::string status = status_text(role);
  const std::string when = fmt::format("at {}, {:.1f} s after start", iso_utc(role.end_time),
                                       seconds_between(role.start_steady, role.end_steady));
  const std::string who = describe_role(role);
  if (stopping_) {
    if (ended_cleanly(role, state_.outcome))
      spdlog::info("role {} (pid {}) stopped: {}", role.plan.name, role.pid, status);
    else
      spdlog::warn("role {} (pid {}) stopped: {}", role.plan.name, role.pid, status);
  } else if (role.plan.finishes_run && role.exit_status == 0) {
    spdlog::info("role {} (pid {}) finished: exit status 0, {:.1f} s after start", role.plan.name, role.pid,
                 seconds_between(role.start_steady, role.end_steady));
    std::vector<std::string> finishers;
    bool all_done = true;
    for (const auto& other : roles_) {
      if (!other.plan.finishes_run) continue;
      finishers.push_back(other.plan.name);
      if (!(other.started && !other.running && other.exit_status == 0)) all_done = false;
    }
    if (all_done) {
      std::string names;
      for (const auto& name : finishers) names += (names.empty() ? "" : ", ") + name;
      state_.outcome = Outcome::kComplete;
      state_.reason = "every finishes_run role exited 0: " + names;
      const bool others = any_running();
      spdlog::info("run complete: {}{}", state_.reason, others ? "; stopping the other roles" : "");
      begin_stop();
    }
  } else if (role.plan.required || role.plan.finishes_run) {
    spdlog::error("{} died: {} {}; stopping the run", who, status, when);
    state_.outcome = Outcome::kFailed;
    state_.reason = "role " + role.plan.name + " died: " + status + " at " + iso_utc(role.end_time);
    begin_stop();
  } else if (role.exit_status == 0) {
    spdlog::info("{} exited: {} {}; it is not required, the run continues", who, status, when);
  } else {
    spdlog::warn("{} died: {} {}; it is not required, the run continues", who, status, when);
    state_.problems.push_back("role " + role.plan.name + " (not required) died: " + status + " at " +
                              iso_utc(role.end_time));
  }
  if (role.signal) remove_shared_memory(role);
  write_record();
}

void Supervisor::begin_stop() {
  if (stopping_) return;
  stopping_ = true;
  bool any = false;
  for (auto& role : roles_) {
    if (!role.running) continue;
    spdlog::debug("sending SIGTERM to role {} (pid {})", role.plan.name, role.pid);
    kill(role.pid, SIGTERM);
    role.term_sent = true;
    any = true;
  }
  if (any)
    kill_deadline_ =
        std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                               std::chrono::duration<double>(std::max(0.0, options_.stop_timeout_s)));
}

void Supervisor::kill_all(const std::string& why) {
  for (auto& role : roles_) {
    if (!role.running || role.kill_sent) continue;
    if (!why.empty()) {
      spdlog::warn("role {} (pid {}) {}: sending SIGKILL", role.plan.name, role.pid, why);
      state_.problems.push_back("role " + role.plan.name + " " + why + " and was killed with SIGKILL");
    } else {
      state_.problems.push_back("role " + role.plan.name + " was killed with SIGKILL on a second signal");
    }
    kill(role.pid, SIGKILL);
    role.kill_sent = true;
  }
  kill_deadline_.reset();
  give_up_deadline_ = std::chrono::steady_clock::now() + kGiveUpAfterKill;
}

std::optional<SteadyTime> Supervisor::next_watch() const {
  std::optional<SteadyTime> next;
  for (std::size_t i = 0; i < roles_.size(); ++i)
    if (roles_[i].running && (!next || next_watch_[i] < *next)) next = next_watch_[i];
  return next;
}

void Supervisor::watch_roles(SteadyTime now) {
  for (std::size_t i = 0; i < roles_.size(); ++i) {
    RoleRun& role = roles_[i];
    if (!role.running || now < next_watch_[i]) continue;  // not reaped yet: the pid is still this role's
    next_watch_[i] = now + (now - role.start_steady < options_.startup_watch_period ? options_.startup_watch_interval
                                                                                    : options_.watch_interval);
    if (const std::optional<char> state = process_state(role.pid)) {
      if (is_stopped_state(*state) && !role.stopped_since) {
        role.stopped_since = now;
        spdlog::warn("role {} (pid {}) is stopped (process state {}: SIGSTOP, SIGTSTP or a debugger)", role.plan.name,
                     role.pid, *state);
      } else if (!is_stopped_state(*state) && role.stopped_since) {
        spdlog::warn("role {} resumed after {:.1f} s (pid {})", role.plan.name,
                     seconds_between(*role.stopped_since, now), role.pid);
        role.stopped_since.reset();
      }
    }
    const std::string fd_directory = "/proc/" + std::to_string(role.pid) + "/fd";
    for (const auto& segment : held_segments(fd_directory, options_.shm_directory)) {
      if (std::binary_search(role.shm_segments.begin(), role.shm_segments.end(), segment)) continue;
      spdlog::debug("role {} (pid {}) holds the Fast DDS shared memory {}", role.plan.name, role.pid, segment);
      role.shm_segments.insert(std::upper_bound(role.shm_segments.begin(), role.shm_segments.end(), segment), segment);
    }
  }
}

void Supervisor::remove_shared_memory(const RoleRun& role) {
  if (role.shm_segments.empty()) return;
  const std::string who = "role " + role.plan.name + " (pid " + std::to_string(role.pid) + ")";
  const std::string how = "killed by " + signal_name(*role.signal);
  if (!options_.remove_crashed_shm) {
    spdlog::info("{} {}: its Fast DDS shared memory stays (--keep-shm): {}", who, how, join(role.shm_segments));
    return;
  }
  const SegmentRemoval removal = remove_dead_segments(role.shm_segments, options_.shm_directory);
  if (!removal.removed.empty())
    spdlog::info("{} {}: removed its Fast DDS shared memory {}", who, how, join(removal.removed));
  for (const auto& kept : removal.kept) spdlog::warn("{} {}: kept the Fast DDS shared memory {}", who, how, kept);
}

void Supervisor::read_pipe(std::size_t index, Stream stream, bool until_empty) {
  Pipes& pipes = *pipes_[index];
  int& fd = stream == Stream::kOut ? pipes.out_fd : pipes.err_fd;
  LineSplitter& splitter = stream == Stream::kOut ? pipes.out : pipes.err;
  char buffer[65536];
  while (fd >= 0) {
    const ssize_t n = read(fd, buffer, sizeof buffer);
    if (n > 0) {
      splitter.feed(buffer, static_cast<std::size_t>(n));
      if (!until_empty) return;
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    splitter.finish();  // end of file (or an error: treated alike)
    close(fd);
    fd = -1;
  }
}

void Supervisor::close_pipes(std::size_t index) {
  Pipes& pipes = *pipes_[index];
  for (int* fd : {&pipes.out_fd, &pipes.err_fd}) {
    if (*fd < 0) continue;
    close(*fd);
    *fd = -1;
  }
}

bool Supervisor::any_running() const {
  return std::any_of(roles_.begin(), roles_.end(), [](const RoleRun& role) { return role.running; });
}

void Supervisor::finish() {
  // What is left in the pipes (a grandchild may still hold one open: not waited for), then partial lines.
  for (std::size_t i = 0; i < roles_.size(); ++i) {
    read_pipe(i, Stream::kOut, true);
    read_pipe(i, Stream::kErr, true);
    pipes_[i]->out.finish();
    pipes_[i]->err.finish();
    close_pipes(i);
  }
  if (state_.outcome == Outcome::kRunning) {
    state_.outcome = Outcome::kFailed;
    state_.reason = "every role ended before the run was complete";
    spdlog::error("{}", state_.reason);
  }
  bool clean = state_.outcome != Outcome::kFailed;
  for (const auto& role : roles_) {
    if (ended_cleanly(role, state_.outcome)) continue;
    clean = false;
    if (state_.outcome != Outcome::kFailed && role.started && !role.kill_sent && !role.running &&
        (role.plan.required || role.plan.finishes_run))
      state_.problems.push_back("role " + role.plan.name + " ended with " + status_text(role));
  }
  state_.exit_status = clean ? 0 : 1;
  state_.ended = std::chrono::system_clock::now();
  write_record();
  const std::string reason = state_.reason.empty() ? "" : " (" + state_.reason + ")";
  if (state_.outcome == Outcome::kFailed)
    spdlog::error("run failed{}; exit status 1", reason);
  else if (clean)
    spdlog::info("run {}{}; every role ended cleanly; exit status 0", outcome_name(state_.outcome), reason);
  else
    spdlog::warn("run {}{}, but not every role ended cleanly: {}; exit status 1", outcome_name(state_.outcome), reason,
                 state_.problems.empty() ? std::string("see launch.yaml") : state_.problems.back());
}

void Supervisor::write_record() {
  if (options_.record_path.empty()) return;
  try {
    write_file_atomically(options_.record_path, format_launch_record(options_.info, state_, roles_));
  } catch (const std::exception& e) {
    spdlog::warn("{}", e.what());
  }
}

}  // namespace mrlc::launch
