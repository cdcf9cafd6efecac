#include "process.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>

extern char** environ;

namespace mrlc::launch {

namespace {

sigset_t handled_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  sigaddset(&set, SIGCHLD);
  return set;
}

}  // namespace

SignalChannel::SignalChannel() {
  struct sigaction action {};
  action.sa_handler = SIG_DFL;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  sigset_t set = handled_signals();
  sigaddset(&set, SIGPIPE);
  if (sigprocmask(SIG_BLOCK, &set, nullptr) != 0)
    throw std::runtime_error(std::string("sigprocmask: ") + std::strerror(errno));
  const sigset_t read_set = handled_signals();
  fd_ = signalfd(-1, &read_set, SFD_NONBLOCK | SFD_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error(std::string("signalfd: ") + std::strerror(errno));
}

SignalChannel::~SignalChannel() {
  if (fd_ >= 0) close(fd_);
}

std::vector<int> SignalChannel::take() {
  std::vector<int> signals;
  signalfd_siginfo info{};
  for (;;) {
    const ssize_t n = read(fd_, &info, sizeof info);
    if (n == static_cast<ssize_t>(sizeof info)) {
      signals.push_back(static_cast<int>(info.ssi_signo));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    break;  // EAGAIN: nothing more
  }
  return signals;
}

std::vector<std::string> merged_environment(const std::vector<std::string>& additions) {
  std::vector<std::string> out;
  auto name_of = [](const std::string& assignment) { return assignment.substr(0, assignment.find('=')); };
  for (char** entry = environ; entry != nullptr && *entry != nullptr; ++entry) {
    const std::string assignment(*entry);
    const std::string name = name_of(assignment);
    if (std::none_of(additions.begin(), additions.end(), [&](const std::string& a) { return name_of(a) == name; }))
      out.push_back(assignment);
  }
  out.insert(out.end(), additions.begin(), additions.end());
  return out;
}

pid_t spawn_process(const std::vector<std::string>& argv, int out_fd, int err_fd, std::string& error,
                    std::string& exec_error, const std::vector<std::string>& environment) {
  error.clear();
  exec_error.clear();
  if (argv.empty()) {
    error = "empty command";
    return -1;
  }
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const auto& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  // Built before fork: the child may only make async-signal-safe calls.
  const std::vector<std::string> env_strings =
      environment.empty() ? std::vector<std::string>{} : merged_environment(environment);
  std::vector<char*> env;
  for (const auto& assignment : env_strings) env.push_back(const_cast<char*>(assignment.c_str()));
  env.push_back(nullptr);
  char** const envp = environment.empty() ? environ : env.data();

  int status_pipe[2];
  if (pipe2(status_pipe, O_CLOEXEC) != 0) {
    error = std::string("pipe: ") + std::strerror(errno);
    return -1;
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    error = std::string("fork: ") + std::strerror(errno);
    close(status_pipe[0]);
    close(status_pipe[1]);
    return -1;
  }
  if (pid == 0) {
    // The child: only async-signal-safe calls until exec.
    close(status_pipe[0]);
    sigset_t empty;
    sigemptyset(&empty);
    sigprocmask(SIG_SETMASK, &empty, nullptr);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);  // the launcher died before prctl
    const int null_fd = open("/dev/null", O_RDWR);
    if (null_fd >= 0) dup2(null_fd, STDIN_FILENO);
    dup2(out_fd >= 0 ? out_fd : null_fd, STDOUT_FILENO);
    dup2(err_fd >= 0 ? err_fd : null_fd, STDERR_FILENO);
    execve(args[0], args.data(), envp);
    const int code = errno;
    [[maybe_unused]] const ssize_t ignored = write(status_pipe[1], &code, sizeof code);
    _exit(127);
  }
  close(status_pipe[1]);
  int code = 0;
  ssize_t n;
  do n = read(status_pipe[0], &code, sizeof code);
  while (n < 0 && errno == EINTR);
  close(status_pipe[0]);
  if (n == static_cast<ssize_t>(sizeof code)) exec_error = std::strerror(code);
  return pid;
}

}  // namespace mrlc::launch
