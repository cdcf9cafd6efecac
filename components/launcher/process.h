// POSIX plumbing of mrlc_launch: the signals it handles in its poll loop, and starting a child process.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace mrlc::launch {

/// SIGINT, SIGTERM, SIGHUP and SIGCHLD, blocked and read from a signalfd, so that no work happens in a
/// signal handler. SIGINT and SIGTERM are reset to their default first (a shell starts background jobs with
/// SIGINT ignored; the roles must start with the default disposition); SIGPIPE is blocked, so a closed
/// stdout gives EPIPE instead of killing the launcher.
/// The signals stay blocked after the destructor (a pending SIGPIPE or SIGINT must not kill the launcher while
/// it reports); children start with an empty mask.
class SignalChannel {
 public:
  SignalChannel();
  ~SignalChannel();
  SignalChannel(const SignalChannel&) = delete;
  SignalChannel& operator=(const SignalChannel&) = delete;

  int fd() const { return fd_; }
  /// The signals that arrived since the last call, in order (never blocks).
  std::vector<int> take();

 private:
  int fd_ = -1;
};

/// Forks and executes argv (argv[0] is the path of the program): stdin from /dev/null, stdout and stderr on
/// the given descriptors, an empty signal mask, SIGTERM when the launcher dies (PR_SET_PDEATHSIG), in the
/// launcher's process group. Returns the pid, or -1 with error set when fork failed. When exec fails the
/// child exits 127 and exec_error says why. environment (K=V each) is added to the launcher's own, replacing a
/// variable of the same name.
pid_t spawn_process(const std::vector<std::string>& argv, int out_fd, int err_fd, std::string& error,
                    std::string& exec_error, const std::vector<std::string>& environment = {});

/// The launcher's environment with the given K=V assignments added (replacing variables of the same name).
std::vector<std::string> merged_environment(const std::vector<std::string>& additions);

}  // namespace mrlc::launch
