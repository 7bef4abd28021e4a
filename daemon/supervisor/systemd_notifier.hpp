#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

// sd_notify(3) for the service manager: READY=1, STATUS=..., WATCHDOG=1, STOPPING=1. Without
// NOTIFY_SOCKET (not started by systemd with Type=notify) every call is a no-op.
namespace spdlog {
class logger;
}

namespace cellguard::supervisor {

class SystemdNotifier {
 public:
  // The first failed message is logged to `logger` (the daemon's); null: spdlog's default logger.
  explicit SystemdNotifier(std::shared_ptr<spdlog::logger> logger = nullptr);

  // Whether NOTIFY_SOCKET is set (read at each call: the environment may change in tests).
  bool enabled() const;

  // Each returns whether the message was sent.
  bool ready();
  // STATUS=text, line breaks as spaces; only when the text differs from the last one sent, so that it
  // may be called on every supervisor tick.
  bool status(std::string_view text);
  bool watchdog();
  bool stopping();
  bool notify(const std::string& assignments);  // raw "KEY=value\n..." message

  std::uint64_t sent() const { return sent_; }
  std::uint64_t failed() const { return failed_; }

  // The interval the service manager expects WATCHDOG=1 within (WATCHDOG_USEC, for this process only),
  // or nullopt when the watchdog is off.
  static std::optional<std::chrono::microseconds> watchdog_interval();

 private:
  std::shared_ptr<spdlog::logger> log_;
  std::uint64_t sent_ = 0;
  std::uint64_t failed_ = 0;
  std::string last_status_;
};

}  // namespace cellguard::supervisor
