#include "tools/replay/recorded_config.hpp"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "daemon/config/controller_config.hpp"

namespace cellguard::replay {
namespace {

namespace fs = std::filesystem;

bool holds(const std::string& path, std::string_view text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream now;
  now << in.rdbuf();
  return now.str() == text;
}

// The recorded text at a path where it can be read: the file itself, or a hidden copy beside it that goes
// away with this object.
class RecordedFile {
 public:
  RecordedFile(std::string_view path, std::string_view text) : path_(path) {
    if (path_.empty() || holds(path_, text)) return;
    static std::atomic<unsigned> counter{0};
    const fs::path original(path_);
    copy_ = (original.parent_path() / ("." + original.filename().string() + ".replay-" +
                                       std::to_string(::getpid()) + "-" + std::to_string(counter++)))
                .string();
    std::ofstream out(copy_, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!out.flush()) {
      std::error_code ignored;
      fs::remove(copy_, ignored);
      throw std::runtime_error("the recorded text of " + path_ + " cannot be written beside it (" + copy_ +
                               ")");
    }
  }
  ~RecordedFile() {
    std::error_code ignored;
    if (!copy_.empty()) fs::remove(copy_, ignored);
  }
  RecordedFile(const RecordedFile&) = delete;
  RecordedFile& operator=(const RecordedFile&) = delete;

  [[nodiscard]] const std::string& path() const noexcept { return copy_.empty() ? path_ : copy_; }

 private:
  std::string path_;
  std::string copy_;
};

}  // namespace

std::unique_ptr<control::ControllerConfig> load_recorded_config(std::string_view config_path,
                                                                std::string_view config_text,
                                                                std::string_view scenario_path,
                                                                std::string_view scenario_text) {
  const RecordedFile config(config_path, config_text);
  const RecordedFile scenario(scenario_path, scenario_text);
  return std::make_unique<control::ControllerConfig>(
      config::load_controller_config(config.path(), scenario.path()));
}

}  // namespace cellguard::replay
