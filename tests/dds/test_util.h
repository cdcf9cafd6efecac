// test_util.h -- small helpers shared by the DDS tests. No test framework:
// the tests fork/exec themselves and must control their exit code and child
// processes directly.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/log/Log.hpp>

namespace mrlc::test {

/// Thrown by CHECK; main() turns it into exit code 1.
struct Failure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

#define MRLC_CHECK(cond, msg)                                                                                          \
  do {                                                                                                                 \
    if (!(cond)) {                                                                                                     \
      throw ::mrlc::test::Failure(std::string(__FILE__) + ":" + std::to_string(__LINE__) + ": " #cond " -- " + (msg)); \
    }                                                                                                                  \
  } while (false)

/// Counts Fast DDS log entries of kind Error and Warning (and prints them),
/// except the known-benign warnings listed in kBenign. Register once per
/// process, before creating any entity.
class LogCounter {
 public:
  static void install() {
    eprosima::fastdds::dds::Log::SetVerbosity(eprosima::fastdds::dds::Log::Warning);
    // Replace the default stdout consumer by ours (which also prints).
    eprosima::fastdds::dds::Log::ClearConsumers();
    eprosima::fastdds::dds::Log::RegisterConsumer(std::make_unique<Consumer>());
  }
  /// Number of errors + non-benign warnings so far (flushes the log first).
  static int count() {
    eprosima::fastdds::dds::Log::Flush();
    return counter().load();
  }

 private:
  // Warnings Fast DDS 2.9 emits in normal operation:
  // * SHM: logged on every buffer invalidation, including the benign ones
  //   (spurious, eProsima/Fast-DDS#6206); shows up at start-up.
  // * RTPS_READER on deleting a participant whose remote writers are still
  //   matched (teardown order, harmless).
  // * SHM: a port segment of a process that was killed (its lock free, so
  //   "NOT Healthy", or "Zombie"), which Fast DDS removes or resets and opens
  //   afresh: the recovery tests SIGKILL roles, and port segments are
  //   shared, so nobody else may remove them (components/launcher/shm.h).
  static constexpr const char* kBenign[] = {
      "Buffer is being invalidated, segment_size may be insufficient",
      "Automatically unmatching on ~WriterProxy",
      "NOT Healthy.",
      ") Removed.",
      "Zombie. Reset the port",
  };

  class Consumer : public eprosima::fastdds::dds::LogConsumer {
   public:
    void Consume(const eprosima::fastdds::dds::Log::Entry& e) override {
      bool benign = false;
      if (e.kind == eprosima::fastdds::dds::Log::Warning) {
        for (const char* b : kBenign) {
          benign = benign || e.message.find(b) != std::string::npos;
        }
      }
      std::fprintf(stderr, "[fastdds %s%s] %s: %s\n",
                   e.kind == eprosima::fastdds::dds::Log::Error ? "ERROR" : "WARNING", benign ? ", known benign" : "",
                   e.context.category != nullptr ? e.context.category : "?", e.message.c_str());
      if (!benign) {
        counter().fetch_add(1);
      }
    }
  };
  static std::atomic<int>& counter() {
    static std::atomic<int> c{0};
    return c;
  }
};

/// A child process running this same executable with other arguments.
/// The destructor kills it (SIGKILL) if still running and reaps it, so a
/// failing parent never leaves a child behind. The child also dies with the
/// parent (PR_SET_PDEATHSIG).
class ChildProcess {
 public:
  explicit ChildProcess(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const auto& a : args) {
      argv.push_back(const_cast<char*>(a.c_str()));
    }
    argv.push_back(nullptr);
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ < 0) {
      throw std::runtime_error("fork failed");
    }
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) {
        _exit(120);  // parent already gone
      }
      execv("/proc/self/exe", argv.data());
      std::perror("execv");
      _exit(121);
    }
  }
  ~ChildProcess() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// Wait for exit; returns the exit code, or -1 on timeout / signal.
  int wait(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        reaped_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      if (std::chrono::steady_clock::now() > end) {
        return -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
};

/// What this process uses of the Fast DDS transports, seen from the kernel (/proc/self), not from the
/// QoS: the files of the shared-memory transport (segments and ports, /dev/shm/fastrtps_*) it has mapped
/// or open, and the UDP sockets it owns. Only looks: nothing is opened in /dev/shm, nothing removed.
struct TransportUse {
  std::set<std::string> shm_files;  ///< /dev/shm/fastrtps_* mapped or open by this process
  int udp_sockets = 0;              ///< sockets of this process listed in /proc/self/net/udp{,6}

  static TransportUse of_this_process() {
    namespace fs = std::filesystem;
    TransportUse use;
    const std::string prefix = "/dev/shm/fastrtps_";
    std::ifstream maps("/proc/self/maps");
    for (std::string line; std::getline(maps, line);) {
      const std::size_t at = line.find(prefix);
      if (at != std::string::npos) {
        use.shm_files.insert(line.substr(at));
      }
    }
    std::set<std::string> socket_inodes;
    std::error_code ec;
    for (const auto& fd : fs::directory_iterator("/proc/self/fd", ec)) {
      std::error_code link_ec;
      const std::string target = fs::read_symlink(fd.path(), link_ec).string();
      if (link_ec) {
        continue;  // e.g. the directory's own fd, closed meanwhile
      }
      if (target.rfind(prefix, 0) == 0) {
        use.shm_files.insert(target);
      } else if (target.rfind("socket:[", 0) == 0 && target.back() == ']') {
        socket_inodes.insert(target.substr(8, target.size() - 9));
      }
    }
    for (const char* table : {"/proc/self/net/udp", "/proc/self/net/udp6"}) {
      std::ifstream in(table);
      std::string line;
      std::getline(in, line);  // header
      while (std::getline(in, line)) {
        // sl local rem st tx:rx tr:when retrnsmt uid timeout inode ...
        std::istringstream fields(line);
        std::string field, inode;
        for (int i = 0; i < 10 && fields >> field; ++i) {
          inode = field;
        }
        if (socket_inodes.count(inode) != 0) {
          ++use.udp_sockets;
        }
      }
    }
    return use;
  }

  std::string describe() const {
    std::string text = std::to_string(udp_sockets) + " UDP socket(s), " + std::to_string(shm_files.size()) +
                       " Fast DDS shared-memory file(s)";
    for (const auto& f : shm_files) {
      text += " " + f;
    }
    return text;
  }
};

/// A pipe used by a child to say "ready" to its parent.
class NotifyPipe {
 public:
  NotifyPipe() {
    if (pipe(fds_) != 0) {
      throw std::runtime_error("pipe failed");
    }
  }
  ~NotifyPipe() {
    close_fd(fds_[0]);
    close_fd(fds_[1]);
  }
  NotifyPipe(const NotifyPipe&) = delete;
  NotifyPipe& operator=(const NotifyPipe&) = delete;

  int write_fd() const { return fds_[1]; }

  /// Parent side: wait for one byte from the child.
  bool wait(std::chrono::milliseconds timeout) {
    close_fd(fds_[1]);  // so EOF is seen if the child dies
    const auto end = std::chrono::steady_clock::now() + timeout;
    fcntl(fds_[0], F_SETFL, O_NONBLOCK);
    while (std::chrono::steady_clock::now() < end) {
      char c = 0;
      const ssize_t n = read(fds_[0], &c, 1);
      if (n == 1) {
        return true;
      }
      if (n == 0) {
        return false;  // child closed without notifying
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  /// Child side.
  static void notify(int fd) {
    const char c = 'R';
    if (fd >= 0 && ::write(fd, &c, 1) != 1) {
      std::perror("notify");
    }
  }

 private:
  static void close_fd(int& fd) {
    if (fd >= 0) {
      close(fd);
      fd = -1;
    }
  }
  int fds_[2] = {-1, -1};
};

}  // namespace mrlc::test
