#include "daemon/supervisor/systemd_notifier.hpp"

#include <spdlog/spdlog.h>
#include <systemd/sd-daemon.h>

#include <cstdlib>
#include <cstring>
#include <utility>

namespace cellguard::supervisor {

SystemdNotifier::SystemdNotifier(std::shared_ptr<spdlog::logger> logger)
    : log_(logger != nullptr ? std::move(logger) : spdlog::default_logger()) {}

bool SystemdNotifier::enabled() const {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  return socket != nullptr && *socket != '\0';
}

bool SystemdNotifier::notify(const std::string& assignments) {
  if (!enabled()) return false;
  const int rc = sd_notify(0, assignments.c_str());
  if (rc > 0) {
    ++sent_;
    return true;
  }
  if (failed_++ == 0) log_->warn("sd_notify failed: {}", std::strerror(-rc));
  return false;
}

bool SystemdNotifier::ready() { return notify("READY=1"); }

bool SystemdNotifier::status(std::string_view text) {
  std::string line(text);
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  if (line == last_status_ && !last_status_.empty()) return false;
  if (!notify("STATUS=" + line)) return false;
  last_status_ = std::move(line);
  return true;
}

bool SystemdNotifier::watchdog() { return notify("WATCHDOG=1"); }

bool SystemdNotifier::stopping() { return notify("STOPPING=1"); }

std::optional<std::chrono::microseconds> SystemdNotifier::watchdog_interval() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) return std::chrono::microseconds(usec);
  return std::nullopt;
}

}  // namespace cellguard::supervisor
