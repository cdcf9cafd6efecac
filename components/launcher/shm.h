// The Fast DDS shared memory of the launcher's own roles: found while they run, removed when one crashed.
//
// A Fast DDS 2.9 participant with the shared-memory transport creates its own segment
// /dev/shm/fastrtps_<hex> and holds an exclusive flock on the companion file fastrtps_<hex>_el, open in
// the process, for as long as the participant lives. It also maps the other participants' segments and
// the domain's port segments fastrtps_port<N> (with fastrtps_port<N>_el and sem.fastrtps_port<N>_mutex),
// which every participant of that domain on the host shares. A participant that ends normally removes its
// own segment; a process killed by a signal leaves it behind (on this machine: a SIGKILLed mrlc_servo left
// fastrtps_<hex> and fastrtps_<hex>_el). `fastdds shm clean` would remove every unlocked segment of the
// host, other programs' too, and their port segments.
//
// So the supervisor reads, while a role runs, which fastrtps_<hex>_el locks it holds open (/proc/<pid>/fd);
// those name its own segments, never a port segment nor another process's segment (mapped, not held). After
// the role ended by a signal it removes exactly those, and only when no process holds the lock any more
// (flock LOCK_EX | LOCK_NB succeeds, which is how Fast DDS itself tells a dead segment).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace mrlc::launch {

/// Where Fast DDS 2.9 keeps its shared-memory files on Linux.
inline const std::filesystem::path kFastDdsShmDirectory = "/dev/shm";

/// A participant's own segment name: "fastrtps_" and hexadecimal digits only (so never a port segment,
/// fastrtps_port<N>, nor a lock file).
bool is_participant_segment(const std::string& name);

/// The own segments of a process, from its descriptor directory (/proc/<pid>/fd): for every descriptor open on
/// <shm_directory>/<segment>_el with <segment> a participant segment name, that name, sorted, once each. Empty
/// when the directory cannot be read (the process is gone).
std::vector<std::string> held_segments(const std::filesystem::path& fd_directory,
                                       const std::filesystem::path& shm_directory = kFastDdsShmDirectory);

struct SegmentRemoval {
  std::vector<std::string> removed;  ///< the files removed (<segment>, <segment>_el), in order
  std::vector<std::string> kept;     ///< "<segment>: why", for each segment left in place
};

/// For each participant segment name: when no process holds <segment>_el (it can be locked exclusively
/// without waiting), removes <shm_directory>/<segment> and <segment>_el while holding that lock; a segment
/// whose lock is held is kept. Names that are not participant segments are kept, untouched. Files already
/// gone are neither removed nor kept.
SegmentRemoval remove_dead_segments(const std::vector<std::string>& segments,
                                    const std::filesystem::path& shm_directory = kFastDdsShmDirectory);

}  // namespace mrlc::launch
