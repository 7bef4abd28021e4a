// `cellguard status` and `cellguard reload` through the real executable, against a fake daemon (a
// ControlServer with fake handlers) started by the test.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "daemon/supervisor/status_json.hpp"
#include "tests/supervisor/sample_status.hpp"
#include "tests/supervisor/supervisor_test_support.hpp"

namespace cellguard::supervisor {
namespace {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// environment: "NAME=value " assignments put before the command.
CommandResult run(const std::string& args, const testing::TempDir& dir, const std::string& environment = "") {
  const std::string err_file = dir.file("stderr.txt");
  const std::string command =
      environment + std::string(CELLGUARD_BINARY_DIR) + "/bin/cellguard " + args + " 2>" + err_file;
  CommandResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer{};
  while (std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe)) r.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (FILE* f = std::fopen(err_file.c_str(), "r")) {
    while (std::size_t n = std::fread(buffer.data(), 1, buffer.size(), f)) r.err.append(buffer.data(), n);
    std::fclose(f);
  }
  return r;
}

class CliControlTest : public ::testing::Test {
 protected:
  void start(ControlHandlers handlers) {
    ControlServerOptions options;
    options.path = socket();
    server_ = std::make_unique<testing::ServerThread>(options, std::move(handlers));
  }
  std::string socket() const { return dir_.file("c.sock"); }

  testing::TempDir dir_;
  std::unique_ptr<testing::ServerThread> server_;
};

TEST_F(CliControlTest, StatusPrintsTheHumanFormat) {
  start({[] { return testing::sample_status(); }, nullptr, nullptr});
  const CommandResult r = run("status --socket " + socket(), dir_);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.out, format_status(testing::sample_status()));
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST_F(CliControlTest, StatusJsonIsTheSchema) {
  start({[] { return testing::sample_status(); }, nullptr, nullptr});
  const CommandResult r = run("status --json --socket " + socket(), dir_);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const DaemonStatus s = status_from_json(nlohmann::json::parse(r.out));
  EXPECT_EQ(s.pid, 4242);
  EXPECT_EQ(s.link.state, "commanding");
  EXPECT_EQ(s.threads.size(), 2u);
  EXPECT_EQ(nlohmann::json::parse(r.out), status_to_json(testing::sample_status()));
}

// --watch asks the daemon once a second; --count bounds it. With --json every update is one JSON line.
TEST_F(CliControlTest, StatusWatchUpdatesOnceASecond) {
  std::atomic<int> asked{0};
  start({[&asked] {
           DaemonStatus s = testing::sample_status();
           s.cdf_n = ++asked;  // tells the updates apart
           return s;
         },
         nullptr, nullptr});
  const auto t0 = std::chrono::steady_clock::now();
  const CommandResult r = run("status --watch --count 3 --json --socket " + socket(), dir_);
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  std::istringstream lines(r.out);
  std::vector<double> cdf;
  for (std::string line; std::getline(lines, line);)
    cdf.push_back(status_from_json(nlohmann::json::parse(line)).cdf_n);
  EXPECT_EQ(cdf, (std::vector<double>{1.0, 2.0, 3.0})) << r.out;
  EXPECT_GE(elapsed_s, 1.9) << "three updates a second apart take two seconds";

  const CommandResult text = run("status --watch --count 2 --socket " + socket(), dir_);
  ASSERT_EQ(text.exit_code, 0) << text.out << text.err;
  EXPECT_EQ(text.out.find("\x1b["), std::string::npos) << "no screen control when not on a terminal";
  std::size_t headers = 0;
  for (std::size_t at = 0; (at = text.out.find("cellguardd ", at)) != std::string::npos; ++at) ++headers;
  EXPECT_EQ(headers, 2u) << text.out;
}

// `cellguard spots`: the spot table of the status, one row per spot, and {"spots": [...]} with the keys of
// commissioning; unknown values (a fault) are null and "-", nothing expected within range is "none".
TEST_F(CliControlTest, SpotsShowsWhatEachSpotSeesAndWhatTheModelExpects) {
  start({[] { return testing::sample_status(); }, nullptr, nullptr});
  const CommandResult json = run("spots --json --socket " + socket(), dir_);
  ASSERT_EQ(json.exit_code, 0) << json.out << json.err;
  const nlohmann::json spots = nlohmann::json::parse(json.out).at("spots");
  const DaemonStatus s = testing::sample_status();
  ASSERT_EQ(spots.size(), s.spots.size());
  for (std::size_t i = 0; i < spots.size(); ++i) {
    std::vector<std::string> keys;
    for (const auto& [k, v] : spots[i].items()) keys.push_back(k);
    EXPECT_EQ(keys,
              (std::vector<std::string>{"channel", "distance", "expected", "fate", "id", "link", "volts"}));
    EXPECT_EQ(spots[i].at("id"), s.spots[i].id);
    EXPECT_EQ(spots[i].at("link"), s.spots[i].link);
    EXPECT_EQ(spots[i].at("channel"), s.spots[i].channel);
    EXPECT_EQ(spots[i].at("fate"), s.spots[i].fate);
  }
  EXPECT_DOUBLE_EQ(spots[0].at("distance").get<double>(), 0.412);
  EXPECT_DOUBLE_EQ(spots[0].at("expected").get<double>(), 0.418);
  EXPECT_DOUBLE_EQ(spots[0].at("volts").get<double>(), 1.25);
  EXPECT_TRUE(spots[1].at("distance").is_null()) << "a fault has no distance";
  EXPECT_EQ(spots[2].at("expected"), "none") << "nothing expected within range";

  const CommandResult text = run("spots --socket " + socket(), dir_);
  ASSERT_EQ(text.exit_code, 0) << text.out << text.err;
  EXPECT_NE(text.out.find("   1  link_2         0   1.250      0.412  cell        0.418  valid\n"),
            std::string::npos)
      << text.out;
  EXPECT_NE(
      text.out.find("   7  link_3         6       -          -  fault       0.900  fault (open wire)\n"),
      std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("  none  nothing in range (beyond maximum range)\n"), std::string::npos)
      << text.out;

  const CommandResult watch = run("spots --watch --count 2 --json --socket " + socket(), dir_);
  ASSERT_EQ(watch.exit_code, 0) << watch.out << watch.err;
  EXPECT_EQ(std::count(watch.out.begin(), watch.out.end(), '\n'), 2) << watch.out;
}

// `cellguard calibrate --record`: the spot's live volts averaged over the time given, appended as one pair
// to the CSV (created with its header), which the fit then reads; a faulty or unknown spot records nothing.
TEST_F(CliControlTest, CalibrateRecordAppendsTheAveragedPair) {
  std::atomic<int> asked{0};
  start({[&asked] {
           DaemonStatus s = testing::sample_status();
           s.spots[0].volts = ++asked % 2 == 0 ? 1.20 : 1.30;  // averages to 1.25
           return s;
         },
         nullptr, nullptr});
  const std::string pairs = dir_.file("spot1.csv");
  const CommandResult r =
      run("calibrate --record --spot 1 --distance 0.4 --seconds 1 --pairs " + pairs + " --socket " + socket(),
          dir_);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_GE(asked.load(), 8);
  std::ifstream in(pairs);
  std::string header, row, extra;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(header, "distance_m,volts");
  ASSERT_EQ(row.substr(0, 7), "0.4000,");
  EXPECT_NEAR(std::stod(row.substr(7)), 1.25, 0.0061) << row;  // an odd count of samples leaves 1/n off
  EXPECT_FALSE(std::getline(in, extra)) << extra;
  // A second distance goes below it.
  ASSERT_EQ(run("calibrate --record --spot 1 --distance 0.6 --seconds 0.5 --pairs " + pairs + " --socket " +
                    socket(),
                dir_)
                .exit_code,
            0);
  std::ifstream again(pairs);
  int lines = 0;
  for (std::string line; std::getline(again, line);) ++lines;
  EXPECT_EQ(lines, 3);

  // A file whose header has the volts first gets its rows that way round; one with another header none.
  const std::string swapped = dir_.file("swapped.csv");
  std::ofstream(swapped) << "# spot 1\nvolts,distance_m\n";
  ASSERT_EQ(run("calibrate --record --spot 1 --distance 0.5 --seconds 0.5 --pairs " + swapped + " --socket " +
                    socket(),
                dir_)
                .exit_code,
            0);
  std::ifstream swapped_in(swapped);
  std::string comment, swapped_header, swapped_row;
  std::getline(swapped_in, comment);
  std::getline(swapped_in, swapped_header);
  std::getline(swapped_in, swapped_row);
  EXPECT_EQ(swapped_row.substr(swapped_row.find(',')), ",0.5000") << swapped_row;
  const std::string other = dir_.file("other.csv");
  std::ofstream(other) << "d,v\n";
  EXPECT_EQ(run("calibrate --record --spot 1 --distance 0.5 --seconds 0.5 --pairs " + other + " --socket " +
                    socket(),
                dir_)
                .exit_code,
            1);
  std::ifstream other_in(other);
  const std::string other_text((std::istreambuf_iterator<char>(other_in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(other_text, "d,v\n") << "nothing appended to a file with another header";

  const CommandResult fault = run(
      "calibrate --record --spot 7 --distance 0.4 --seconds 0.5 --pairs " + pairs + " --socket " + socket(),
      dir_);
  EXPECT_EQ(fault.exit_code, 1);
  EXPECT_NE(fault.err.find("usable samples"), std::string::npos) << fault.err;
  const CommandResult unknown = run(
      "calibrate --record --spot 3 --distance 0.4 --seconds 0.5 --pairs " + pairs + " --socket " + socket(),
      dir_);
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.err.find("spot 3 is not in the daemon's spot table"), std::string::npos) << unknown.err;
  const CommandResult no_distance =
      run("calibrate --record --spot 1 --pairs " + pairs + " --socket " + socket(), dir_);
  EXPECT_EQ(no_distance.exit_code, 2);
  std::ifstream last(pairs);
  lines = 0;
  for (std::string line; std::getline(last, line);) ++lines;
  EXPECT_EQ(lines, 3) << "a refused recording appends nothing";
}

TEST_F(CliControlTest, SocketFromTheEnvironment) {
  start({[] { return testing::sample_status(); }, nullptr, nullptr});
  const CommandResult r = run("status --json", dir_, "CELLGUARD_SOCKET=" + socket() + " ");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(status_from_json(nlohmann::json::parse(r.out)).pid, 4242);
}

TEST_F(CliControlTest, ReloadAppliedExitsZero) {
  start({nullptr, [] { return ReloadOutcome::applied({"detection.d_min: changed from '0.20' to '0.25'"}); },
         nullptr});
  const CommandResult r = run("reload --socket " + socket(), dir_);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.out, "applied\n  detection.d_min: changed from '0.20' to '0.25'\n");
}

TEST_F(CliControlTest, ReloadRejectedPrintsTheReasonAndExitsOne) {
  const std::string reason =
      "/etc/cellguard/cellguard.yaml:5: robot.urdf: changed from 'a.urdf' to 'b.urdf'; this needs a restart "
      "of "
      "cellguardd";
  start({nullptr, [reason] { return ReloadOutcome::rejected(reason); }, nullptr});
  const CommandResult r = run("reload --socket " + socket(), dir_);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_EQ(r.out, "rejected: " + reason + "\n");
}

TEST_F(CliControlTest, ResetRearmedExitsZero) {
  start({nullptr, nullptr, [] { return ResetOutcome{true, "link re-armed"}; }});
  const CommandResult r = run("reset --socket " + socket(), dir_);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.out, "rearmed: link re-armed\n");
}

TEST_F(CliControlTest, ResetRefusedPrintsTheReasonAndExitsOne) {
  start({nullptr, nullptr, [] {
           return ResetOutcome{false, "no fresh robot state: the controller is still silent"};
         }});
  const CommandResult r = run("reset --socket " + socket(), dir_);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_EQ(r.out, "refused: no fresh robot state: the controller is still silent\n");
}

TEST_F(CliControlTest, UnreachableDaemonIsOneClearLineAndExitOne) {
  const std::string missing = dir_.file("nobody.sock");
  for (const char* command : {"status", "spots", "reload", "reset"}) {
    const CommandResult r = run(std::string(command) + " --socket " + missing, dir_);
    EXPECT_EQ(r.exit_code, 1) << command;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(r.err, "cellguard: cannot reach the daemon at " + missing +
                         ": No such file or directory (is cellguardd running? --socket)\n")
        << command;
  }
}

TEST_F(CliControlTest, DaemonErrorIsReported) {
  start({[]() -> DaemonStatus { throw std::runtime_error("not started yet"); }, nullptr, nullptr});
  const CommandResult r = run("status --socket " + socket(), dir_);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("not started yet"), std::string::npos) << r.err;
}

TEST_F(CliControlTest, HelpNamesTheOptions) {
  for (const char* command : {"status", "spots", "reload", "reset"}) {
    const CommandResult r = run(std::string(command) + " --help", dir_);
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_NE(r.out.find("--socket"), std::string::npos) << r.out;
  }
}

}  // namespace
}  // namespace cellguard::supervisor
