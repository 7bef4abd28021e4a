// The status as Prometheus text: every family announced once before its samples, its samples in one group,
// one-hot enumerations, NaN for what is unknown.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <sstream>
#include <string>

#include "daemon/plant/prometheus_text.hpp"
#include "tests/supervisor/sample_status.hpp"

namespace cellguard::plant {
namespace {

std::string metric_of(const std::string& sample_line) {
  const std::string name = sample_line.substr(0, sample_line.find_first_of("{ "));
  return name;
}

TEST(PrometheusText, EveryFamilyIsAnnouncedOnceAndItsSamplesFormOneGroup) {
  const std::string text = prometheus_text(supervisor::testing::sample_status());
  std::istringstream lines(text);
  std::set<std::string> announced;
  std::set<std::string> finished;
  std::string current;
  int samples = 0;
  for (std::string line; std::getline(lines, line);) {
    ASSERT_FALSE(line.empty());
    if (line.rfind("# HELP ", 0) == 0) {
      const std::string name = line.substr(7, line.find(' ', 7) - 7);
      EXPECT_TRUE(announced.insert(name).second) << "announced twice: " << name;
      continue;
    }
    if (line.rfind("# TYPE ", 0) == 0) continue;
    const std::string name = metric_of(line);
    EXPECT_TRUE(announced.count(name)) << "sample before its # HELP: " << line;
    if (name != current) {
      EXPECT_FALSE(finished.count(name)) << "samples of " << name << " not in one group";
      if (!current.empty()) finished.insert(current);
      current = name;
    }
    ++samples;
  }
  EXPECT_GT(samples, 40);
}

TEST(PrometheusText, CarriesTheStatusFigures) {
  supervisor::DaemonStatus s = supervisor::testing::sample_status();
  const std::string text = prometheus_text(s);
  for (const char* line :
       {"cellguard_up 1\n", "cellguard_danger_level{level=\"medium\"} 1\n",
        "cellguard_danger_level{level=\"stop\"} 0\n", "cellguard_cdf_n 9.25\n",
        "cellguard_task_scale_f 0.625\n", "cellguard_link_state{state=\"commanding\"} 1\n",
        "cellguard_spot_distance_meters{spot=\"1\"} 0.412\n",
        "cellguard_spot_distance_meters{spot=\"7\"} NaN\n", "cellguard_spot_fault{spot=\"7\"} 1\n",
        "cellguard_thread_cycles_total{thread=\"control\"} 900001\n",
        "cellguard_thread_wakeup_seconds{thread=\"control\",stat=\"max\"} 6.1e-05\n",
        "cellguard_state_to_command_seconds{stage=\"step\",stat=\"p50\"} 3.3e-05\n",
        "cellguard_state_to_command_seconds{stage=\"to_link\",stat=\"p99\"} 8e-06\n",
        "cellguard_link_late_answers_total 4\n", "cellguard_link_held_answers_total 9\n",
        "cellguard_link_send_failures_total 2\n", "cellguard_link_peer_filter_failures_total 1\n"}) {
    EXPECT_NE(text.find(line), std::string::npos) << line << text;
  }
  // A label value is escaped, whatever a free-text field holds.
  s.override_reason = "a \"quoted\" reason";
  EXPECT_NE(prometheus_text(s).find(R"(cellguard_override{reason="a \"quoted\" reason"} 1)"),
            std::string::npos);
}

}  // namespace
}  // namespace cellguard::plant
