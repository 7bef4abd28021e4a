#include "daemon/plant/metrics_server.hpp"

#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <mutex>
#include <thread>

namespace cellguard::plant {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

constexpr auto kClientTimeout = std::chrono::seconds(5);
constexpr const char* kContentType = "text/plain; version=0.0.4; charset=utf-8";

}  // namespace

struct MetricsServer::Impl {
  asio::io_context io{1};
  tcp::acceptor acceptor{io};
  std::thread thread;
  std::mutex text_mutex;  // publish() (supervisor thread) against the answers (this server's thread)
  std::string text = "# no status published yet\n";
  std::atomic<std::uint64_t> served{0};

  // One connection: one request, one answer, closed.
  struct Session : std::enable_shared_from_this<Session> {
    Session(tcp::socket socket, Impl& server) : stream(std::move(socket)), impl(server) {}
    beast::tcp_stream stream;
    Impl& impl;
    beast::flat_buffer buffer;
    http::request<http::string_body> request;
    http::response<http::string_body> response;

    void start() {
      stream.expires_after(kClientTimeout);
      http::async_read(stream, buffer, request,
                       [self = shared_from_this()](beast::error_code e, std::size_t) {
                         if (!e) self->answer();
                       });
    }
    void answer() {
      response.version(request.version());
      response.keep_alive(false);
      if (request.method() != http::verb::get && request.method() != http::verb::head) {
        response.result(http::status::method_not_allowed);
        response.set(http::field::allow, "GET, HEAD");
        response.body() = "only GET /metrics\n";
      } else if (request.target() != "/metrics") {
        response.result(http::status::not_found);
        response.body() = "cellguard serves /metrics\n";
      } else {
        response.result(http::status::ok);
        response.set(http::field::content_type, kContentType);
        const std::lock_guard<std::mutex> lock(impl.text_mutex);
        response.body() = impl.text;
      }
      response.prepare_payload();
      if (request.method() == http::verb::head) response.body().clear();
      ++impl.served;
      http::async_write(stream, response, [self = shared_from_this()](beast::error_code, std::size_t) {
        beast::error_code ignored;
        self->stream.socket().shutdown(tcp::socket::shutdown_send, ignored);
      });
    }
  };

  void accept() {
    acceptor.async_accept(asio::make_strand(io), [this](beast::error_code e, tcp::socket socket) {
      if (e == asio::error::operation_aborted) return;
      if (!e) std::make_shared<Session>(std::move(socket), *this)->start();
      accept();
    });
  }
};

MetricsServer::MetricsServer(const std::string& address, std::uint16_t port)
    : impl_(std::make_unique<Impl>()) {
  beast::error_code e;
  const asio::ip::address ip = asio::ip::make_address(address, e);
  if (e) throw PlantError("metrics: '" + address + "' is not an IP address");
  const tcp::endpoint endpoint(ip, port);
  if (impl_->acceptor.open(endpoint.protocol(), e); e) throw PlantError("metrics: socket: " + e.message());
  impl_->acceptor.set_option(asio::socket_base::reuse_address(true), e);
  if (impl_->acceptor.bind(endpoint, e); e) {
    throw PlantError("metrics: cannot listen on " + address + ":" + std::to_string(port) + ": " +
                     e.message());
  }
  if (impl_->acceptor.listen(asio::socket_base::max_listen_connections, e); e) {
    throw PlantError("metrics: listen: " + e.message());
  }
  impl_->accept();
  impl_->thread = std::thread([this] { impl_->io.run(); });
}

MetricsServer::~MetricsServer() {
  impl_->io.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

std::uint16_t MetricsServer::port() const noexcept { return impl_->acceptor.local_endpoint().port(); }

void MetricsServer::publish(std::string metrics_text) {
  const std::lock_guard<std::mutex> lock(impl_->text_mutex);
  impl_->text = std::move(metrics_text);
}

std::uint64_t MetricsServer::requests_served() const noexcept { return impl_->served.load(); }

}  // namespace cellguard::plant
