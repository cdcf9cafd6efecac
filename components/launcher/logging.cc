#include "logging.h"

#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "output.h"

namespace mrlc::launch {

namespace {

constexpr const char* kPattern = "[%H:%M:%S.%e] [launch] [%^%l%$] %v";

/// The launcher's log file: the lines logged before it is named are kept, then written first. When the file
/// cannot be opened or written, the terminal sink says so and from then on prints every line this sink takes.
class FileSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  explicit FileSink(std::shared_ptr<spdlog::sinks::sink> terminal) : terminal_(std::move(terminal)) {}

  void attach(const std::filesystem::path& path) {
    std::lock_guard<std::mutex> lock(mutex_);
    try {
      file_ = std::make_unique<LogFile>(path);
    } catch (const std::exception& e) {
      give_up(e.what());
      return;
    }
    for (const std::string& text : pending_)
      if (!file_->write(text)) return give_up("cannot write " + path.string() + ": " + file_->error());
    pending_.clear();
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    if (failed_) return;
    spdlog::memory_buf_t formatted;
    formatter_->format(msg, formatted);
    std::string text(formatted.data(), formatted.size());
    if (!file_) {
      pending_.push_back(std::move(text));
      return;
    }
    if (!file_->write(text)) give_up("cannot write " + file_->path().string() + ": " + file_->error());
  }
  void flush_() override {}

 private:
  void give_up(const std::string& why) {
    failed_ = true;
    file_.reset();
    pending_.clear();
    const std::string text = why + ": every line of the launcher's log is printed here from now on";
    terminal_->log(spdlog::details::log_msg("launch", spdlog::level::warn, text));
    terminal_->set_level(std::min(terminal_->level(), level()));
  }

  std::shared_ptr<spdlog::sinks::sink> terminal_;
  std::unique_ptr<LogFile> file_;
  std::vector<std::string> pending_;
  bool failed_ = false;
};

std::shared_ptr<spdlog::sinks::sink> g_terminal;
std::shared_ptr<FileSink> g_file;
spdlog::level::level_enum g_print_level = spdlog::level::info;

}  // namespace

void set_up_launcher_log(spdlog::level::level_enum print_level, spdlog::level::level_enum file_level) {
  g_print_level = print_level;
  g_terminal = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  g_terminal->set_level(print_level);
  g_file = std::make_shared<FileSink>(g_terminal);
  g_file->set_level(file_level);
  auto logger = std::make_shared<spdlog::logger>("launch", spdlog::sinks_init_list{g_terminal, g_file});
  logger->set_pattern(kPattern);
  logger->set_level(std::min(print_level, file_level));
  logger->flush_on(spdlog::level::trace);
  spdlog::set_default_logger(logger);
}

void log_launcher_to_file(const std::filesystem::path& path) {
  if (g_file) g_file->attach(path);
}

void notice(const std::string& text) {
  spdlog::info("{}", text);
  if (g_terminal && g_terminal->level() > spdlog::level::info && g_print_level <= spdlog::level::warn)
    g_terminal->log(spdlog::details::log_msg("launch", spdlog::level::info, text));
}

}  // namespace mrlc::launch
