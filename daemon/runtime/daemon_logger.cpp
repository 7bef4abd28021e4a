#include "daemon/runtime/daemon_logger.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/sinks/systemd_sink.h>
#include <spdlog/spdlog.h>

#include <cstdlib>

namespace cellguard::runtime {

std::shared_ptr<spdlog::logger> make_daemon_logger() {
  if (std::getenv("JOURNAL_STREAM") != nullptr) {
    return std::make_shared<spdlog::logger>("cellguardd", std::make_shared<spdlog::sinks::systemd_sink_mt>());
  }
  return std::make_shared<spdlog::logger>("cellguardd",
                                          std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
}

}  // namespace cellguard::runtime
