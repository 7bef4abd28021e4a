// `cellguard placement`: the command line of the issue, the report's keys, a table the daemon loads, and
// the same figures from `evaluate` on the same seed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "tests/support/run_command.hpp"

namespace {

using cellguard::testing::run_program;
namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("placement_command_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(PlacementCommand, OptimiseWritesATableAndAReportThatEvaluateReproduces) {
  const fs::path table = scratch("table.yaml");
  const fs::path report = scratch("report.json");
  const auto run =
      run_program("cellguard", "placement optimise --spots 4 --samples 256 --validation 192 --seed 3 --out " +
                                   table.string() + " --report " + report.string());
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("placement: detection matrix"), std::string::npos) << run.out;  // progress
  const nlohmann::json figures = read_json(report);
  for (const char* key : {"detection_optimisation", "detection_validation", "ci95", "objective", "gap",
                          "time_s", "nodes", "samples"}) {
    EXPECT_TRUE(figures.contains(key)) << key;
  }
  EXPECT_EQ(figures["samples"], 256);
  EXPECT_GE(figures["nodes"].get<int>(), 200);
  const double validation = figures["detection_validation"];
  EXPECT_LE(figures["ci95"][0].get<double>(), validation);
  EXPECT_GE(figures["ci95"][1].get<double>(), validation);
  EXPECT_GE(figures["objective"].get<double>(), figures["greedy"]["objective"].get<double>());

  const auto evaluate = run_program("cellguard", "placement evaluate " + table.string() +
                                                     " --samples 256 --validation 192 --seed 3 --json");
  ASSERT_EQ(evaluate.exit_code, 0) << evaluate.out;
  const nlohmann::json evaluated = nlohmann::json::parse(evaluate.out.substr(evaluate.out.find('{')));
  EXPECT_DOUBLE_EQ(evaluated["detection_validation"].get<double>(), validation);
  EXPECT_EQ(evaluated["nodes"], 4);
  fs::remove_all(table.parent_path());
}

TEST(PlacementCommand, KeepExtendsATableForTheSamplesItDoesNotDetect) {
  const fs::path table = scratch("kept.yaml");
  const fs::path report = scratch("kept.json");
  const std::string kept = std::string(CELLGUARD_SOURCE_DIR) + "/config/spots/irb140-20.yaml";
  const auto run = run_program("cellguard", "placement optimise --keep " + kept +
                                                " --spots 3 --samples 256 --validation 192 --seed 3 --out " +
                                                table.string() + " --report " + report.string());
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("placement: keeping the 20 spots of"), std::string::npos) << run.out;
  const nlohmann::json figures = read_json(report);
  EXPECT_EQ(figures["spots"], 23);
  EXPECT_EQ(figures["kept"]["spots"], 20);
  const int left = figures["kept"]["samples_left"];
  EXPECT_LT(left, 256);
  // The new spots detect samples the kept ones miss: the table does better than the kept one alone.
  const auto alone = run_program(
      "cellguard", "placement evaluate " + kept + " --samples 256 --validation 192 --seed 3 --json");
  ASSERT_EQ(alone.exit_code, 0) << alone.out;
  const nlohmann::json kept_figures = nlohmann::json::parse(alone.out.substr(alone.out.find('{')));
  EXPECT_DOUBLE_EQ(kept_figures["detection_optimisation"].get<double>(), (256.0 - left) / 256.0);
  EXPECT_GT(figures["detection_optimisation"].get<double>(),
            kept_figures["detection_optimisation"].get<double>());
  // The kept spots come first as they were; the new ones are 21-23 on channels 20-22.
  std::ifstream in(table);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("{id: 1, link: link_1"), std::string::npos) << text;
  EXPECT_NE(text.find("{id: 23, "), std::string::npos) << text;
  EXPECT_NE(text.find("channel: 22, calibration: nominal}"), std::string::npos) << text;
  EXPECT_EQ(text.find("{id: 24, "), std::string::npos) << text;

  const auto not_coverage =
      run_program("cellguard", "placement optimise --keep " + kept + " --spots 3 --objective paper --out " +
                                   table.string());
  EXPECT_EQ(not_coverage.exit_code, 2) << not_coverage.out;
  const auto too_many =
      run_program("cellguard", "placement optimise --keep " + kept + " --spots 109 --out " + table.string());
  EXPECT_EQ(too_many.exit_code, 2) << too_many.out;
  EXPECT_NE(too_many.out.find("would exceed 128"), std::string::npos) << too_many.out;
  // Refused before anything is drawn: a task file that the sample generation would fail on is not read.
  const auto too_many_first = run_program(
      "cellguard",
      "placement optimise --keep " + kept + " --spots 109 --setup " + std::string(CELLGUARD_SOURCE_DIR) +
          "/config/placement/irb140-close.yaml --tasks /nonexistent/task.yaml --out " + table.string());
  EXPECT_EQ(too_many_first.exit_code, 2) << too_many_first.out;
  EXPECT_NE(too_many_first.out.find("would exceed 128"), std::string::npos) << too_many_first.out;
  fs::remove_all(table.parent_path());
}

TEST(PlacementCommand, TheCloseApproachTableSeesHandsNearTheArmInTheTaskPosesMoreOften) {
  const std::string root = CELLGUARD_SOURCE_DIR;
  const std::string common =
      " --setup " + root + "/config/placement/irb140-close.yaml --tasks " + root +
      "/config/scenarios/pick-and-place.yaml " + root +
      "/config/scenarios/two-workers.yaml --samples 400 --validation 400 --seed 5 --json";
  const auto figure = [&](const std::string& table) {
    const auto run =
        run_program("cellguard", "placement evaluate " + root + "/config/spots/" + table + common);
    EXPECT_EQ(run.exit_code, 0) << run.out;
    EXPECT_NE(run.out.find("task poses of 2 scenario(s)"), std::string::npos) << run.out;
    return nlohmann::json::parse(run.out.substr(run.out.find('{')))["detection_validation"].get<double>();
  };
  // A seed the table was not made with; the table keeps the 22 spots and adds 8.
  const double kept = figure("irb140-22.yaml");
  const double close = figure("irb140-30-close.yaml");
  EXPECT_GT(close, kept + 0.05) << kept << " -> " << close;
  // --tasks needs close approaches in the set-up.
  const auto plain =
      run_program("cellguard", "placement evaluate " + root + "/config/spots/irb140-22.yaml --tasks " + root +
                                   "/config/scenarios/two-workers.yaml");
  EXPECT_EQ(plain.exit_code, 2) << plain.out;
  EXPECT_NE(plain.out.find("person.close_reach is 0"), std::string::npos) << plain.out;
}

// `plan` on small sets: the table it writes is the smallest prefix size it reports as reaching the target,
// its report's curves cover the far and the close set up to --max-spots, and an unreachable target gives
// the --max-spots table with reached false.
TEST(PlacementCommand, PlanWritesTheSmallestTableForTheTargetAndTheCurves) {
  const fs::path table = scratch("plan.yaml");
  const fs::path report = scratch("plan.json");
  const std::string sets = " --samples 200 --validation 200 --seed 5 --max-spots 12 --out " + table.string() +
                           " --report " + report.string();
  const auto run = run_program("cellguard", "placement plan --target 0.5" + sets);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  nlohmann::json r = read_json(report);
  ASSERT_TRUE(r["reached"].get<bool>()) << r.dump(2);
  const int spots = r["spots"].get<int>();
  EXPECT_GE(r["far"]["ci95"][0].get<double>(), 0.5);
  ASSERT_EQ(r["curve"]["far"].size(), 12u);
  ASSERT_EQ(r["curve"]["close"].size(), 12u);
  // No greedy prefix below the answer reaches the target (the exact search may only go lower).
  for (int k = 1; k < spots; ++k) EXPECT_LT(r["curve"]["far"][k - 1]["lower95"].get<double>(), 0.5) << k;
  std::ifstream in(table);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("{id: " + std::to_string(spots) + ", "), std::string::npos) << text;
  EXPECT_EQ(text.find("{id: " + std::to_string(spots + 1) + ", "), std::string::npos) << text;
  const auto evaluated = run_program("cellguard", "placement evaluate " + table.string() +
                                                      " --samples 200 --validation 200 --seed 5 --json");
  ASSERT_EQ(evaluated.exit_code, 0) << evaluated.out;
  EXPECT_EQ(nlohmann::json::parse(evaluated.out)["detection_validation"], r["far"]["detection_validation"]);

  const auto unreachable = run_program("cellguard", "placement plan --target 0.999" + sets);
  ASSERT_EQ(unreachable.exit_code, 0) << unreachable.out;
  r = read_json(report);
  EXPECT_FALSE(r["reached"].get<bool>());
  EXPECT_EQ(r["spots"].get<int>(), 12);
  EXPECT_NE(unreachable.out.find("NOT reached"), std::string::npos) << unreachable.out;
  fs::remove_all(table.parent_path());
}

TEST(PlacementCommand, BadInputIsOneLineAndExitCodeTwo) {
  const fs::path table = scratch("bad.yaml");
  const auto too_many = run_program("cellguard", "placement optimise --spots 129 --out " + table.string());
  EXPECT_EQ(too_many.exit_code, 2) << too_many.out;
  const auto objective =
      run_program("cellguard", "placement optimise --spots 3 --objective best --out " + table.string());
  EXPECT_EQ(objective.exit_code, 2) << objective.out;
  const auto missing = run_program("cellguard", "placement evaluate /nonexistent/table.yaml");
  EXPECT_EQ(missing.exit_code, 2) << missing.out;
  for (const char* plan : {"--target 1.5", "--target 0.9 --max-spots 129", "--target 0.9 --target-set all"}) {
    const auto bad =
        run_program("cellguard", std::string("placement plan ") + plan + " --out " + table.string());
    EXPECT_EQ(bad.exit_code, 2) << plan << ": " << bad.out;
  }
  fs::remove_all(table.parent_path());
}

}  // namespace
