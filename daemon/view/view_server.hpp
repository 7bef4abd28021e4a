#pragma once
// The cell's live view (docs/view.md): the Foxglove WebSocket protocol v1 (subprotocols
// foxglove.websocket.v1 and foxglove.sdk.v1) with three JSON channels, /cell/scene, /cell/state and
// /cell/spots, and the page of the view at GET / on the same port. One thread of its own, not real-time: it
// asks its source for the newest frame rate_hz times a second and sends it to the subscribers. Read-only:
// nothing a client sends changes the daemon. A client whose messages pile up (it does not read) is dropped,
// one past max_clients is refused, as is one that offers no known subprotocol.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "control/cell_model.hpp"
#include "daemon/view/view_frame.hpp"

namespace cellguard::view {

class ViewError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ViewServerSettings {
  std::string address = "127.0.0.1";
  std::uint16_t port = 8765;  // 0: any free port (see port())
  double rate_hz = 25.0;
  int max_clients = 4;
  std::string page_dir;   // holds index.html; empty: page_directory()
  std::string three_dir;  // Debian's libjs-three; empty: /usr/share/javascript/three
  std::string name = "cellguard";
};

// The page's folder: the installed one for an installed executable, else the source tree's.
std::string page_directory();

// A recorded log's playback, steered from the page (`cellguard view`); the daemon's view has none.
struct Playback {
  std::function<void(bool playing)> play;
  std::function<void(double time_s)> seek;
};

struct ViewCounters {
  std::uint64_t clients = 0;        // connected now
  std::uint64_t accepted = 0;       // WebSocket clients accepted so far
  std::uint64_t refused = 0;        // past max_clients or no known subprotocol
  std::uint64_t dropped = 0;        // slow or stuck clients dropped
  std::uint64_t messages_sent = 0;  // message data frames queued to clients
  std::uint64_t pages_served = 0;   // HTTP answers
  std::uint64_t frames_built = 0;   // ticks that had a frame to send
};

class ViewServer {
 public:
  // Called on the server's thread; nullopt: nothing to show yet.
  using Source = std::function<std::optional<ViewFrame>()>;

  // Binds and starts serving; throws ViewError.
  ViewServer(const ViewServerSettings& settings, const control::CellModel& cell, Source source,
             Playback playback = {});
  ~ViewServer();  // closes every connection and joins the thread
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  [[nodiscard]] std::uint16_t port() const noexcept;
  [[nodiscard]] std::string url() const;  // http://address:port/
  [[nodiscard]] ViewCounters counters() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellguard::view
