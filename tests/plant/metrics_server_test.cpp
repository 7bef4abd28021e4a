// The metrics server against a real HTTP client (curl): GET /metrics answers the published text with the
// exposition content type; other paths and methods are refused; a client that sends nothing does not keep
// others waiting.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

#include "daemon/plant/metrics_server.hpp"
#include "tests/support/run_command.hpp"

namespace cellguard::plant {
namespace {

using cellguard::testing::run_shell;

std::string url(const MetricsServer& server, const std::string& path) {
  return "http://127.0.0.1:" + std::to_string(server.port()) + path;
}

TEST(MetricsServer, AnswersThePublishedTextToCurl) {
  MetricsServer server("127.0.0.1", 0);
  ASSERT_NE(server.port(), 0);
  server.publish("cellguard_up 1\ncellguard_cdf_n 2.5\n");
  const cellguard::testing::CommandResult r = run_shell("curl -s -i --max-time 5 " + url(server, "/metrics"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("HTTP/1.1 200 OK"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Content-Type: text/plain; version=0.0.4; charset=utf-8"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\r\n\r\ncellguard_up 1\ncellguard_cdf_n 2.5\n"), std::string::npos) << r.out;

  server.publish("cellguard_up 1\ncellguard_cdf_n 7\n");
  EXPECT_EQ(run_shell("curl -s --max-time 5 " + url(server, "/metrics")).out,
            "cellguard_up 1\ncellguard_cdf_n 7\n");
  EXPECT_GE(server.requests_served(), 2u);
}

TEST(MetricsServer, RefusesOtherPathsAndMethods) {
  MetricsServer server("127.0.0.1", 0);
  EXPECT_EQ(run_shell("curl -s -o /dev/null -w '%{http_code}' --max-time 5 " + url(server, "/")).out, "404");
  EXPECT_EQ(
      run_shell("curl -s -o /dev/null -w '%{http_code}' --max-time 5 -X POST " + url(server, "/metrics")).out,
      "405");
}

TEST(MetricsServer, ASilentClientDoesNotBlockTheOthers) {
  MetricsServer server("127.0.0.1", 0);
  server.publish("cellguard_up 1\n");
  const int silent = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(server.port());
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(silent, reinterpret_cast<sockaddr*>(&to), sizeof to), 0);
  EXPECT_EQ(run_shell("curl -s --max-time 2 " + url(server, "/metrics")).out, "cellguard_up 1\n");
  ::close(silent);
}

TEST(MetricsServer, ABadAddressOrATakenPortIsAClearError) {
  EXPECT_THROW(MetricsServer("not-an-address", 0), PlantError);
  MetricsServer first("127.0.0.1", 0);
  try {
    MetricsServer second("127.0.0.1", first.port());
    FAIL() << "a second server on the same port";
  } catch (const PlantError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:" + std::to_string(first.port())),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace cellguard::plant
