#include "daemon/view/view_server.hpp"

#include <pthread.h>

#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <vector>

#include "daemon/view/view_scene.hpp"

namespace cellguard::view {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using nlohmann::json;

constexpr auto kRequestTimeout = std::chrono::seconds(5);  // to send the HTTP request (or upgrade)
constexpr auto kIdleTimeout = std::chrono::seconds(10);    // WebSocket: no pong to a ping this long: gone
constexpr std::size_t kMaxClientMessage = 64 * 1024;       // bytes of one client message
constexpr std::size_t kMaxQueued = 24;                     // messages waiting for one client: 8 frames
constexpr auto kStuckAfter = std::chrono::seconds(2);      // one write pending this long: the client is gone
constexpr int kSendBuffer = 256 * 1024;                    // SO_SNDBUF of a client's socket

constexpr const char* kSubprotocols[] = {"foxglove.sdk.v1", "foxglove.websocket.v1"};

enum Channel : std::uint32_t { kScene = 1, kState = 2, kSpots = 3 };

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The subprotocol to answer with: the first one the client offers that this server speaks; empty: none.
std::string choose_subprotocol(std::string_view offered) {
  while (!offered.empty()) {
    const std::size_t comma = offered.find(',');
    std::string_view item = offered.substr(0, comma);
    offered = comma == std::string_view::npos ? std::string_view() : offered.substr(comma + 1);
    while (!item.empty() && (item.front() == ' ' || item.front() == '\t')) item.remove_prefix(1);
    while (!item.empty() && (item.back() == ' ' || item.back() == '\t')) item.remove_suffix(1);
    for (const char* known : kSubprotocols) {
      if (item == known) return known;
    }
  }
  return {};
}

std::string status_message(int level, const std::string& message) {
  return json{{"op", "status"}, {"level", level}, {"message", message}}.dump();
}

// One frame for the wire: opcode 1, subscription id and timestamp (little-endian), then the payload.
std::array<unsigned char, 13> message_header(std::uint32_t subscription, std::uint64_t timestamp_ns) {
  std::array<unsigned char, 13> h{};
  h[0] = 0x01;
  for (int i = 0; i < 4; ++i)
    h[static_cast<std::size_t>(1 + i)] = static_cast<unsigned char>(subscription >> (8 * i));
  for (int i = 0; i < 8; ++i)
    h[static_cast<std::size_t>(5 + i)] = static_cast<unsigned char>(timestamp_ns >> (8 * i));
  return h;
}

struct Outgoing {
  bool binary = false;
  std::array<unsigned char, 13> header{};
  std::shared_ptr<const std::string> payload;
};

}  // namespace

std::string page_directory() {
#ifdef CELLGUARD_VIEW_INSTALLED_PAGE
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error && std::filesystem::equivalent(exe.parent_path(), CELLGUARD_INSTALLED_BINDIR, error)) {
    return CELLGUARD_VIEW_INSTALLED_PAGE;
  }
#endif
  return CELLGUARD_VIEW_SOURCE_PAGE;
}

struct ViewServer::Impl {
  struct Session;

  asio::io_context io{1};
  tcp::acceptor acceptor{io};
  asio::steady_timer timer{io};
  std::thread thread;
  ViewServerSettings settings;
  SceneBuilder scene;
  Source source;
  Playback playback;
  std::string page, three, orbit_controls;
  std::string server_info, advertise;
  std::vector<std::shared_ptr<Session>> sessions;
  std::chrono::steady_clock::duration period{};
  std::chrono::steady_clock::time_point next_tick{};

  std::atomic<std::uint64_t> clients{0}, accepted{0}, refused{0}, dropped{0}, sent{0}, pages{0}, frames{0};

  Impl(const ViewServerSettings& s, const control::CellModel& cell, Source src, Playback p)
      : settings(s), scene(cell), source(std::move(src)), playback(std::move(p)) {}

  void accept();
  void tick();
  void remove(const Session* session) {
    std::erase_if(sessions, [session](const std::shared_ptr<Session>& s) { return s.get() == session; });
    clients = sessions.size();
  }

  struct Session : std::enable_shared_from_this<Session> {
    Impl& server;
    beast::tcp_stream stream;
    beast::flat_buffer buffer;
    std::optional<http::request_parser<http::string_body>> parser;
    http::request<http::string_body> upgrade_request;
    http::response<http::string_body> response;
    std::unique_ptr<websocket::stream<beast::tcp_stream>> ws;
    std::deque<Outgoing> queue;
    bool writing = false;
    bool closed = false;
    std::chrono::steady_clock::time_point write_started{};
    std::map<std::uint32_t, std::uint32_t> subscriptions;  // subscription id -> channel id

    Session(tcp::socket socket, Impl& impl) : server(impl), stream(std::move(socket)) {}

    void start() {
      stream.expires_after(kRequestTimeout);
      parser.emplace();
      parser->header_limit(8 * 1024);
      parser->body_limit(4 * 1024);
      http::async_read(stream, buffer, *parser,
                       [self = shared_from_this()](beast::error_code e, std::size_t) {
                         if (!e) self->on_request();
                       });
    }

    void answer_http(http::status status, std::string body, const char* type = "text/plain; charset=utf-8") {
      const auto& request = parser->get();
      response.version(request.version());
      response.keep_alive(false);
      response.result(status);
      response.set(http::field::server, "cellguard view");
      response.set(http::field::content_type, type);
      response.set(http::field::cache_control, "no-cache");
      response.body() = std::move(body);
      response.prepare_payload();
      if (request.method() == http::verb::head) response.body().clear();
      ++server.pages;
      http::async_write(stream, response, [self = shared_from_this()](beast::error_code, std::size_t) {
        beast::error_code ignored;
        self->stream.socket().shutdown(tcp::socket::shutdown_send, ignored);
      });
    }

    void on_request() {
      const auto& request = parser->get();
      if (websocket::is_upgrade(request)) {
        if (server.sessions.size() >= static_cast<std::size_t>(server.settings.max_clients)) {
          ++server.refused;
          answer_http(http::status::service_unavailable,
                      "cellguard view: " + std::to_string(server.settings.max_clients) +
                          " clients already (daemon.view.max_clients)\n");
          return;
        }
        const std::string subprotocol =
            choose_subprotocol(std::string(request[http::field::sec_websocket_protocol]));
        if (subprotocol.empty()) {
          ++server.refused;
          answer_http(http::status::bad_request,
                      "cellguard view: offer the subprotocol foxglove.websocket.v1 or foxglove.sdk.v1\n");
          return;
        }
        upgrade(subprotocol);
        return;
      }
      if (request.method() != http::verb::get && request.method() != http::verb::head) {
        answer_http(http::status::method_not_allowed, "cellguard view is read-only: GET only\n");
        return;
      }
      const std::string target(request.target());
      const auto serve = [this](const std::string& body, const char* type) {
        if (body.empty()) {
          answer_http(http::status::not_found, "not installed (see docs/view.md)\n");
        } else {
          answer_http(http::status::ok, body, type);
        }
      };
      if (target == "/" || target == "/index.html") {
        serve(server.page, "text/html; charset=utf-8");
      } else if (target == "/three/three.min.js") {
        serve(server.three, "text/javascript; charset=utf-8");
      } else if (target == "/three/OrbitControls.js") {
        serve(server.orbit_controls, "text/javascript; charset=utf-8");
      } else {
        answer_http(http::status::not_found, "cellguard view serves /\n");
      }
    }

    void upgrade(const std::string& subprotocol) {
      beast::error_code ignored;
      stream.socket().set_option(asio::socket_base::send_buffer_size(kSendBuffer), ignored);
      stream.expires_never();
      ws = std::make_unique<websocket::stream<beast::tcp_stream>>(std::move(stream));
      websocket::stream_base::timeout timeouts;
      timeouts.handshake_timeout = kRequestTimeout;
      timeouts.idle_timeout = kIdleTimeout;
      timeouts.keep_alive_pings = true;
      ws->set_option(timeouts);
      ws->read_message_max(kMaxClientMessage);
      ws->set_option(websocket::stream_base::decorator([subprotocol](websocket::response_type& r) {
        r.set(http::field::server, "cellguard view");
        r.set(http::field::sec_websocket_protocol, subprotocol);
      }));
      server.sessions.push_back(shared_from_this());
      server.clients = server.sessions.size();
      upgrade_request = parser->release();
      ws->async_accept(upgrade_request, [self = shared_from_this()](beast::error_code e) {
        if (e) {
          self->close();
          return;
        }
        ++self->server.accepted;
        self->send_text(self->server.server_info);
        self->send_text(self->server.advertise);
        self->read();
      });
    }

    void read() {
      buffer.clear();
      ws->async_read(buffer, [self = shared_from_this()](beast::error_code e, std::size_t) {
        if (e) {
          self->close();
          return;
        }
        if (!self->ws->got_text()) {
          self->send_text(
              status_message(2, "binary client messages are not taken: this server is read-only"));
        } else {
          self->on_text(beast::buffers_to_string(self->buffer.data()));
        }
        if (!self->closed) self->read();
      });
    }

    void on_text(const std::string& text) {
      const json message = json::parse(text, nullptr, false);
      if (message.is_discarded() || !message.is_object() || !message.contains("op") ||
          !message["op"].is_string()) {
        send_text(status_message(2, "not a JSON object with an op"));
        return;
      }
      const std::string op = message["op"];
      if (op == "subscribe") {
        subscribe(message);
      } else if (op == "unsubscribe") {
        if (!message.contains("subscriptionIds") || !message["subscriptionIds"].is_array()) {
          send_text(status_message(2, "unsubscribe: subscriptionIds must be an array"));
          return;
        }
        for (const json& id : message["subscriptionIds"]) {
          if (id.is_number_unsigned()) subscriptions.erase(id.get<std::uint32_t>());
        }
      } else if (op == "cellguard.playback" && server.playback.play) {
        const std::string action = message.value("action", "");
        if (action == "play" || action == "pause") {
          server.playback.play(action == "play");
        } else if (action == "seek" && message.contains("time_s") && message["time_s"].is_number()) {
          server.playback.seek(message["time_s"].get<double>());
        } else {
          send_text(status_message(2, "cellguard.playback: action play, pause or seek with time_s"));
        }
      } else {
        send_text(status_message(2, "'" + op + "' is not taken: this server is read-only and serves " +
                                        "subscribe and unsubscribe"));
      }
    }

    void subscribe(const json& message) {
      if (!message.contains("subscriptions") || !message["subscriptions"].is_array()) {
        send_text(status_message(2, "subscribe: subscriptions must be an array"));
        return;
      }
      for (const json& s : message["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s["id"].is_number_unsigned() ||
            !s.contains("channelId") || !s["channelId"].is_number_unsigned()) {
          send_text(status_message(2, "subscribe: each subscription needs an id and a channelId"));
          continue;
        }
        const auto id = s["id"].get<std::uint64_t>();
        const auto channel = s["channelId"].get<std::uint64_t>();
        if (id > 0xffffffffULL || channel < kScene || channel > kSpots) {
          send_text(status_message(2, "subscribe: no channel " + std::to_string(channel)));
        } else if (subscriptions.contains(static_cast<std::uint32_t>(id))) {
          send_text(status_message(2, "subscribe: subscription id " + std::to_string(id) + " is in use"));
        } else {
          subscriptions[static_cast<std::uint32_t>(id)] = static_cast<std::uint32_t>(channel);
        }
      }
    }

    bool subscribed_to(std::uint32_t channel) const {
      for (const auto& [id, c] : subscriptions) {
        if (c == channel) return true;
      }
      return false;
    }

    void send_text(const std::string& text) {
      Outgoing out;
      out.payload = std::make_shared<const std::string>(text);
      enqueue(std::move(out));
    }

    void send_message(std::uint32_t channel, std::uint64_t timestamp_ns,
                      const std::shared_ptr<const std::string>& payload) {
      for (const auto& [id, c] : subscriptions) {
        if (c != channel) continue;
        Outgoing out;
        out.binary = true;
        out.header = message_header(id, timestamp_ns);
        out.payload = payload;
        enqueue(std::move(out));
        ++server.sent;
      }
    }

    // Bounded: a client that lets messages pile up is dropped, not waited for.
    void enqueue(Outgoing out) {
      if (closed) return;
      if (queue.size() >= kMaxQueued) {
        drop();
        return;
      }
      queue.push_back(std::move(out));
      if (!writing) write_next();
    }

    void write_next() {
      if (queue.empty() || closed) {
        writing = false;
        return;
      }
      writing = true;
      write_started = std::chrono::steady_clock::now();
      const Outgoing& out = queue.front();
      ws->binary(out.binary);
      auto done = [self = shared_from_this()](beast::error_code e, std::size_t) {
        if (e) {
          self->close();
          return;
        }
        self->queue.pop_front();
        self->write_next();
      };
      if (out.binary) {
        const std::array<asio::const_buffer, 2> buffers{asio::buffer(out.header), asio::buffer(*out.payload)};
        ws->async_write(buffers, std::move(done));
      } else {
        ws->async_write(asio::buffer(*out.payload), std::move(done));
      }
    }

    bool stuck(std::chrono::steady_clock::time_point now) const {
      return writing && now - write_started > kStuckAfter;
    }

    void drop() {
      ++server.dropped;
      close();
    }

    // Closes the socket at once (no closing handshake: a client that does not read would hold it up).
    void close() {
      if (closed) return;
      closed = true;
      queue.clear();
      if (ws) {
        beast::error_code ignored;
        beast::get_lowest_layer(*ws).socket().close(ignored);
      }
      server.remove(this);
    }
  };
};

void ViewServer::Impl::accept() {
  acceptor.async_accept(io, [this](beast::error_code e, tcp::socket socket) {
    if (e == asio::error::operation_aborted) return;
    if (!e) std::make_shared<Session>(std::move(socket), *this)->start();
    accept();
  });
}

void ViewServer::Impl::tick() {
  const auto now = std::chrono::steady_clock::now();
  // Fixed rate; after a stall the next tick is one period on, without a burst to catch up.
  next_tick = std::max(next_tick + period, now);
  timer.expires_at(next_tick);
  timer.async_wait([this](beast::error_code e) {
    if (!e) tick();
  });
  for (const auto& session : std::vector<std::shared_ptr<Session>>(sessions)) {
    if (session->stuck(now)) session->drop();
  }
  if (sessions.empty()) return;
  std::optional<ViewFrame> frame = source();
  if (!frame) return;
  ++frames;
  const auto timestamp_ns = static_cast<std::uint64_t>(std::llround(std::max(0.0, frame->time_s) * 1e9));
  const std::array<std::uint32_t, 3> channels{kScene, kState, kSpots};
  for (const std::uint32_t channel : channels) {
    bool wanted = false;
    for (const auto& s : sessions) wanted = wanted || s->subscribed_to(channel);
    if (!wanted) continue;
    const auto payload = std::make_shared<const std::string>(channel == kScene   ? scene.scene_json(*frame)
                                                             : channel == kState ? scene.state_json(*frame)
                                                                                 : scene.spots_json(*frame));
    for (const auto& session : std::vector<std::shared_ptr<Session>>(sessions)) {
      session->send_message(channel, timestamp_ns, payload);
    }
  }
}

ViewServer::ViewServer(const ViewServerSettings& settings, const control::CellModel& cell, Source source,
                       Playback playback)
    : impl_(std::make_unique<Impl>(settings, cell, std::move(source), std::move(playback))) {
  Impl& d = *impl_;
  if (!(settings.rate_hz > 0.0 && settings.rate_hz <= 100.0))
    throw ViewError("view: rate_hz must be in (0, 100]");
  if (settings.max_clients < 1) throw ViewError("view: max_clients must be at least 1");
  const std::filesystem::path page_dir = settings.page_dir.empty() ? std::filesystem::path(page_directory())
                                                                   : std::filesystem::path(settings.page_dir);
  const std::filesystem::path three_dir = std::filesystem::path(
      settings.three_dir.empty() ? std::string("/usr/share/javascript/three") : settings.three_dir);
  d.page = read_file(page_dir / "index.html");
  d.three = read_file(three_dir / "build" / "three.min.js");
  d.orbit_controls = read_file(three_dir / "examples" / "js" / "controls" / "OrbitControls.js");

  d.server_info =
      json{{"op", "serverInfo"},
           {"name", settings.name},
           {"capabilities", json::array()},
           {"supportedEncodings", json::array()},
           {"metadata", {{"units", "SI (m, s, rad)"}, {"read_only", "true"}}},
           {"sessionId", std::to_string(std::chrono::system_clock::now().time_since_epoch().count())}}
          .dump();
  const auto channel = [](std::uint32_t id, const char* topic, const char* schema_name, std::string schema) {
    return json{{"id", id},
                {"topic", topic},
                {"encoding", "json"},
                {"schemaName", schema_name},
                {"schema", std::move(schema)},
                {"schemaEncoding", "jsonschema"}};
  };
  d.advertise = json{{"op", "advertise"},
                     {"channels",
                      {channel(kScene, "/cell/scene", "foxglove.SceneUpdate", scene_schema()),
                       channel(kState, "/cell/state", "cellguard.State", state_schema()),
                       channel(kSpots, "/cell/spots", "cellguard.Spots", spots_schema())}}}
                    .dump();

  beast::error_code e;
  const asio::ip::address ip = asio::ip::make_address(settings.address, e);
  if (e) throw ViewError("view: '" + settings.address + "' is not an IP address");
  const tcp::endpoint endpoint(ip, settings.port);
  if (d.acceptor.open(endpoint.protocol(), e); e) throw ViewError("view: socket: " + e.message());
  d.acceptor.set_option(asio::socket_base::reuse_address(true), e);
  if (d.acceptor.bind(endpoint, e); e) {
    throw ViewError("view: cannot listen on " + settings.address + ":" + std::to_string(settings.port) +
                    ": " + e.message());
  }
  if (d.acceptor.listen(asio::socket_base::max_listen_connections, e); e) {
    throw ViewError("view: listen: " + e.message());
  }
  d.period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / settings.rate_hz));
  d.next_tick = std::chrono::steady_clock::now();
  d.accept();
  asio::post(d.io, [&d] { d.tick(); });
  d.thread = std::thread([&d] {
    pthread_setname_np(pthread_self(), "cg-view");  // for top -H and tools/bench-view; not a real-time thread
    d.io.run();
  });
}

ViewServer::~ViewServer() {
  impl_->io.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
  impl_->sessions.clear();
}

std::uint16_t ViewServer::port() const noexcept { return impl_->acceptor.local_endpoint().port(); }

std::string ViewServer::url() const {
  return "http://" + impl_->settings.address + ":" + std::to_string(port()) + "/";
}

ViewCounters ViewServer::counters() const noexcept {
  const Impl& d = *impl_;
  return {d.clients.load(), d.accepted.load(), d.refused.load(), d.dropped.load(),
          d.sent.load(),    d.pages.load(),    d.frames.load()};
}

}  // namespace cellguard::view
