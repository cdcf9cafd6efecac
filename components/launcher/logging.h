// The launcher's own log: spdlog's default logger, "launch", "[HH:MM:SS.mmm] [launch] [level] text". It goes
// to stderr from the print level up and, once log_launcher_to_file() has named the file, into that file from
// the file level up (the lines before that are kept and written first). notice(): the few info lines a person
// must see even when the terminal shows warnings only (where the logs are).
#pragma once

#include <spdlog/common.h>

#include <filesystem>
#include <string>

namespace mrlc::launch {

/// Makes the "launch" logger the default one: stderr from print_level up, the file (once named) from file_level up.
void set_up_launcher_log(spdlog::level::level_enum print_level, spdlog::level::level_enum file_level);

/// From now on the launcher's log also goes into this file, appended. When it cannot be opened or written, a
/// warning says so and every line of file_level and up is printed instead.
void log_launcher_to_file(const std::filesystem::path& path);

/// An info line that is also printed when the terminal shows warnings only (not when it shows errors only, or
/// nothing: --log-level error, critical, off).
void notice(const std::string& text);

}  // namespace mrlc::launch
