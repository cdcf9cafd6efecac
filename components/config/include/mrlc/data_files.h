// Where a program finds the project's data files (configuration, deployments, QoS profiles) when it runs from
// an installation instead of the build tree. The Debian package (packaging/) puts the programs in <prefix>/bin
// and the data in <prefix>/share/mrlc with the checkout's own relative paths (config/, deploy/, idl/), so a
// path named relative to the checkout, as every README does, is found beside the installed program too.
#pragma once

#include <filesystem>
#include <string>
#include <system_error>

namespace mrlc {

/// <directory of /proc/self/exe>/../share/mrlc, the installed data of the running program (whether or not it
/// exists: in the build tree, build/share/mrlc does not); empty when /proc/self/exe cannot be read.
inline std::filesystem::path installed_data_directory() {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error || self.empty()) return {};
  return (self.parent_path().parent_path() / "share" / "mrlc").lexically_normal();
}

/// The installed copy of a data file named by its path relative to the checkout (config/seiko_tt3000.yaml),
/// or an empty path when there is none (an absolute path, a path that climbs out with "..", no installation).
inline std::filesystem::path installed_data_file(const std::string& relative) {
  namespace fs = std::filesystem;
  const fs::path given = fs::path(relative).lexically_normal();
  if (relative.empty() || given.is_absolute() || given.empty() || *given.begin() == "..") return {};
  const fs::path data = installed_data_directory();
  std::error_code error;
  if (data.empty() || !fs::is_regular_file(data / given, error)) return {};
  return data / given;
}

/// A data file as the user named it: the path itself when it exists (relative to the working directory, as
/// always) or is absolute; otherwise its installed copy when there is one; otherwise the path unchanged, so
/// that the caller's "not found" names what was written.
inline std::string find_data_file(const std::string& path) {
  std::error_code error;
  if (path.empty() || std::filesystem::path(path).is_absolute() || std::filesystem::exists(path, error)) return path;
  const std::filesystem::path installed = installed_data_file(path);
  return installed.empty() ? path : installed.string();
}

}  // namespace mrlc
