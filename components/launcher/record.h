// <run dir>/launch.yaml: the launcher's version, the deployment and command line, every role's command,
// argv, host, pid, start and end times, exit status or signal and who stopped it, and the run's outcome
// with its reason. Written when the launch starts and rewritten as roles end, always atomically.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "run_state.h"

namespace mrlc::launch {

std::string format_launch_record(const LaunchInfo& info, const RunState& state, const std::vector<RoleRun>& roles);

/// Writes path.tmp then renames it over path. Throws std::runtime_error on failure.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

}  // namespace mrlc::launch
