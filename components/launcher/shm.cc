#include "shm.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace mrlc::launch {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPrefix = "fastrtps_";
constexpr const char* kLockSuffix = "_el";

bool ends_with(const std::string& text, const std::string& tail) {
  return text.size() >= tail.size() && text.compare(text.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

bool is_participant_segment(const std::string& name) {
  const std::string prefix = kPrefix;
  if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) return false;
  return std::all_of(name.begin() + static_cast<std::ptrdiff_t>(prefix.size()), name.end(),
                     [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

std::vector<std::string> held_segments(const fs::path& fd_directory, const fs::path& shm_directory) {
  std::vector<std::string> segments;
  std::error_code error;
  fs::directory_iterator entries(fd_directory, error);
  if (error) return segments;
  fs::path directory = shm_directory.lexically_normal();
  if (directory.filename().empty()) directory = directory.parent_path();  // "/dev/shm/"
  for (const auto& entry : entries) {
    std::error_code link_error;
    const fs::path target = fs::read_symlink(entry.path(), link_error);
    if (link_error || target.parent_path().lexically_normal() != directory) continue;
    const std::string file = target.filename().string();
    if (!ends_with(file, kLockSuffix)) continue;
    const std::string segment = file.substr(0, file.size() - std::strlen(kLockSuffix));
    if (is_participant_segment(segment)) segments.push_back(segment);
  }
  std::sort(segments.begin(), segments.end());
  segments.erase(std::unique(segments.begin(), segments.end()), segments.end());
  return segments;
}

SegmentRemoval remove_dead_segments(const std::vector<std::string>& segments, const fs::path& shm_directory) {
  SegmentRemoval result;
  for (const auto& segment : segments) {
    if (!is_participant_segment(segment)) {
      result.kept.push_back(segment + ": not a Fast DDS participant segment");
      continue;
    }
    const std::string lock_name = segment + kLockSuffix;
    const fs::path segment_path = shm_directory / segment;
    const fs::path lock_path = shm_directory / lock_name;
    const int fd = open(lock_path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0 && errno != ENOENT) {
      result.kept.push_back(segment + ": cannot open " + lock_name + ": " + std::strerror(errno));
      continue;
    }
    if (fd >= 0 && flock(fd, LOCK_EX | LOCK_NB) != 0) {
      result.kept.push_back(segment + (errno == EWOULDBLOCK
                                           ? std::string(": a live process holds its lock")
                                           : ": cannot lock " + lock_name + ": " + std::strerror(errno)));
      close(fd);
      continue;
    }
    // No process holds the lock (or it is gone with its owner): the segment is dead.
    if (unlink(segment_path.c_str()) == 0)
      result.removed.push_back(segment);
    else if (errno != ENOENT)
      result.kept.push_back(segment + ": cannot remove it: " + std::strerror(errno));
    if (fd >= 0) {
      if (unlink(lock_path.c_str()) == 0)
        result.removed.push_back(lock_name);
      else if (errno != ENOENT)
        result.kept.push_back(segment + ": cannot remove " + lock_name + ": " + std::strerror(errno));
      close(fd);  // releases the lock, now on a file without a name
    }
  }
  return result;
}

}  // namespace mrlc::launch
