// mrlc_topic record, play and info FILE.mcap: a domain's topics to an MCAP file and back (mrlc_mcap).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "session.h"

namespace mrlc::topic_tool {

struct RecordOptions {
  std::vector<std::string> patterns{"*"};  ///< topic globs (fnmatch)
  std::string out = "recording.mcap";
  double duration_s = 0.0;  ///< 0: until SIGINT/SIGTERM
  std::string compression = "zstd";
  std::vector<std::string> idl_files;  ///< schemas for types the writers announce no complete TypeObject of
  double progress_s = 1.0;             ///< a progress line every S seconds (0: none)
};

struct PlayOptions {
  std::string file;
  double rate = 1.0;
  std::vector<std::string> patterns{"*"};
  bool loop = false;
  double match_timeout_s = 5.0;  ///< wait up to this for every writer to match a reader first
};

int run_record(const Options& o, const RecordOptions& r);
int run_play(const Options& o, const PlayOptions& p);
/// `mrlc_topic info FILE.mcap`: the recording's summary section (topics, types, counts, duration, drops).
int run_file_info(const std::string& file, bool json);

/// Of IDL files as (path, text), the text of the first that declares `type_name`'s struct (its last scope
/// component), if any: record --idl, and serve's built-in idl/mrlc.idl.
std::optional<std::string> idl_declaring(const std::vector<std::pair<std::string, std::string>>& idl_files,
                                         const std::string& type_name);

/// The name of the Metadata record mrlc_topic record writes at the end, and of its TypeObject attachments.
inline constexpr const char* kRecordingMetadata = "mrlc_topic record";
inline constexpr const char* kTypeObjectAttachmentPrefix = "fastdds/type_object/";

}  // namespace mrlc::topic_tool
