#include "tools/cli/placement_command.hpp"

#include <sys/wait.h>
#include <CLI/CLI.hpp>

#include <bit>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "daemon/config/cell_config.hpp"
#include "daemon/config/controller_config.hpp"
#include "tools/placement/candidate_nodes.hpp"
#include "tools/placement/detection_matrix.hpp"
#include "tools/placement/placement_setup.hpp"
#include "tools/placement/plan.hpp"
#include "tools/placement/report.hpp"
#include "tools/placement/samples.hpp"
#include "tools/placement/selection.hpp"
#include "tools/simulation/start_pose.hpp"

namespace cellguard::tools {
namespace {

namespace fs = std::filesystem;
using placement::DetectionMatrix;
using placement::Sample;
using placement::SampleSet;
using placement::Selection;
using Clock = std::chrono::steady_clock;

constexpr int kExitBadInput = 2;
constexpr int kExitFailure = 1;
constexpr double kPaperDetection = 0.89;  // Sec. V-C: 20 spots of 254 nodes, 3000 samples
constexpr int kPaperSpots = 20;

struct CommonOptions {
  std::string config_path;
  std::string setup_path;  // empty: placement/irb140.yaml beside the configuration
  int samples = 3000;
  int validation = 3000;
  std::uint64_t seed = 1;
  int threads = 0;
  std::vector<std::string> task_scenarios;  // --tasks: close approaches in these scenarios' task poses
};

struct OptimiseOptions {
  CommonOptions common;
  int spots = 0;
  std::string objective = "coverage";
  double p_thr = 0.95;
  double time_limit_s = 60.0;
  std::string out_path;
  std::string report_path;
  std::string curve_path;
  std::string keep_path;  // a table to extend: its spots stay, --spots more are chosen
};

struct PlanOptions {
  CommonOptions common;
  double target = 0.9;
  std::string target_set = "far";
  int max_spots = 64;
  std::string close_setup_path;  // empty: placement/irb140-close.yaml beside the configuration
  double time_limit_s = 60.0;
  std::string out_path;
  std::string report_path;
  std::string curve_path;
};

struct EvaluateOptions {
  CommonOptions common;
  std::string table_path;
  bool json = false;
};

[[noreturn]] void refuse(const std::string& message, int code = kExitBadInput) {
  std::cerr << "cellguard placement: " << message << '\n';
  throw CLI::RuntimeError(code);
}

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// What every run needs: the robot, the range, the set-up and both sample sets.
struct Problem {
  config::CellConfig cell;
  placement::PlacementSetup setup;
  std::string setup_path;
  std::vector<Sample> optimisation;
  std::vector<Sample> validation;
};

// The joint configurations along one cycle of each scenario's task, every kTaskPoseStep of task time, each
// solved from the one before (the first from the simulator's start pose), so that they follow one branch
// as the robot does.
constexpr double kTaskPoseStep = 0.1;  // s

std::vector<control::JointVector> task_poses(const CommonOptions& options) {
  std::vector<control::JointVector> poses;
  for (const std::string& scenario : options.task_scenarios) {
    if (!fs::exists(scenario)) refuse(scenario + ": no such scenario (--tasks)");
    const control::ControllerConfig config = config::load_controller_config(options.config_path, scenario);
    control::JointVector q = sim::default_seed();
    const double cycle = config.task.cycle_duration();
    for (double t = 0.0; t <= cycle; t += kTaskPoseStep) {
      const sim::StartPoseResult solved =
          sim::solve_tcp_pose(config.cell.robot, config.task.sample(t).pose, q);
      if (!solved.converged) {
        char when[32];
        std::snprintf(when, sizeof when, "%.1f", t);
        refuse(scenario + ": the task pose at " + when + " s is out of the robot's reach (--tasks)");
      }
      q = solved.q;
      poses.push_back(q);
    }
  }
  if (!poses.empty()) {
    std::cerr << "placement: " << poses.size() << " task poses of " << options.task_scenarios.size()
              << " scenario(s) for the close approaches\n";
  }
  return poses;
}

// `before_samples` checks what depends on the cell only, before the (possibly long) sample generation.
Problem load_problem(const CommonOptions& options,
                     const std::function<void(const Problem&)>& before_samples = {}) {
  if (options.samples < 1 || options.samples > 1000000) refuse("--samples must lie in 1..1000000");
  if (options.validation < 1 || options.validation > 1000000) refuse("--validation must lie in 1..1000000");
  Problem problem;
  problem.cell = config::load_cell_config(options.config_path);
  problem.setup_path =
      options.setup_path.empty()
          ? (fs::path(options.config_path).parent_path() / "placement" / "irb140.yaml").string()
          : options.setup_path;
  if (!fs::exists(problem.setup_path))
    refuse(problem.setup_path + ": no such placement set-up (see --setup)");
  problem.setup = placement::load_placement_setup(problem.setup_path);
  const auto& robot = problem.cell.cell.robot;
  if (!options.task_scenarios.empty() && !(problem.setup.person.close_reach > 0.0)) {
    refuse("--tasks places the robot of the close approaches, and " + problem.setup_path +
           " has none (person.close_reach is 0)");
  }
  if (before_samples) before_samples(problem);
  const std::vector<control::JointVector> poses = task_poses(options);
  problem.optimisation = placement::generate_samples(robot, problem.setup.person, options.samples,
                                                     options.seed, SampleSet::kOptimisation, poses);
  problem.validation = placement::generate_samples(robot, problem.setup.person, options.validation,
                                                   options.seed, SampleSet::kValidation, poses);
  return problem;
}

// Progress on stderr at every tenth of the samples.
std::function<void(int, int)> progress_printer(const std::string& what) {
  auto last_tenth = std::make_shared<int>(0);
  return [what, last_tenth](int done, int total) {
    const int tenth = done * 10 / total;
    if (tenth > *last_tenth) {
      *last_tenth = tenth;
      std::cerr << "placement: " << what << ' ' << done << '/' << total << " samples\n";
    }
  };
}

DetectionMatrix detection(const Problem& problem, std::span<const control::Spot> spots,
                          std::span<const Sample> samples, int threads, const std::string& what) {
  placement::DetectionSettings settings;
  settings.range_m = problem.cell.cell.detection.max_range;
  settings.close_seen_within_m = problem.setup.person.close_seen_within_m;
  settings.threads = threads;
  if (!what.empty()) settings.progress = progress_printer(what);
  return placement::compute_detection_matrix(problem.cell.cell.robot, problem.cell.cell.wire, spots, samples,
                                             settings);
}

// Samples in which the person is farther than the sensor's range from every link that can carry a spot.
double out_of_range_fraction(const Problem& problem, std::span<const Sample> samples) {
  int count = 0;
  for (const Sample& sample : samples) {
    count += placement::person_link_distance(problem.cell.cell.robot, sample) >
             problem.cell.cell.detection.max_range;
  }
  return static_cast<double>(count) / static_cast<double>(samples.size());
}

std::vector<int> all_of(int count) {
  std::vector<int> nodes(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) nodes[static_cast<std::size_t>(i)] = i;
  return nodes;
}

// Detection of a whole spot table on a sample set: the fraction, the count and the 95 % interval.
struct TableFigures {
  int detected = 0;
  int samples = 0;
  double fraction() const { return samples > 0 ? static_cast<double>(detected) / samples : 0.0; }
  std::array<double, 2> ci95() const { return placement::clopper_pearson(detected, samples); }
};

TableFigures table_figures(const Problem& problem, std::span<const control::Spot> spots,
                           std::span<const Sample> samples, int threads) {
  const DetectionMatrix matrix = detection(problem, spots, samples, threads, "");
  return {placement::covered_samples(matrix, all_of(matrix.nodes())), matrix.samples()};
}

nlohmann::json figures_json(const TableFigures& optimisation, const TableFigures& validation) {
  const auto ci = validation.ci95();
  return {{"detection_optimisation", optimisation.fraction()},
          {"detection_validation", validation.fraction()},
          {"ci95", {ci[0], ci[1]}}};
}

std::string percent(double fraction, int decimals = 1) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f %%", decimals, 100.0 * fraction);
  return buffer;
}

std::string fixed(double value, int decimals) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

// Detection on `matrix` of every prefix of `order`.
std::vector<double> prefix_detection(const DetectionMatrix& matrix, const std::vector<int>& order) {
  std::vector<double> curve;
  for (const int count : placement::prefix_detected(matrix, order, static_cast<int>(order.size()))) {
    curve.push_back(static_cast<double>(count) / matrix.samples());
  }
  return curve;
}

void run_gnuplot(const std::string& text, const std::string& png_path, const std::string& csv_path) {
  FILE* pipe = ::popen("gnuplot 2>&1", "w");
  if (pipe == nullptr) refuse("--curve needs gnuplot (Debian package gnuplot-nox)", kExitFailure);
  std::fwrite(text.data(), 1, text.size(), pipe);
  const int status = ::pclose(pipe);
  if (status != 0)
    refuse("gnuplot failed drawing " + png_path + " (is gnuplot-nox installed?)", kExitFailure);
  std::cerr << "placement: curve " << png_path << " (data " << csv_path << ")\n";
}

// The paper's Fig. 9: detection against the number of spots, greedy coverage and the paper's cost, on the
// validation set; the data beside the PNG as CSV.
void write_curve(const std::string& png_path, const DetectionMatrix& optimisation,
                 const DetectionMatrix& validation, const TableFigures& reference, int reference_spots,
                 const TableFigures& chosen, int spots) {
  const std::vector<double> greedy = prefix_detection(validation, placement::greedy_order(optimisation));
  const std::vector<double> paper = prefix_detection(validation, placement::paper_order(optimisation));
  const std::string csv_path = fs::path(png_path).replace_extension(".csv").string();
  {
    std::ofstream csv(csv_path);
    if (!csv) refuse(csv_path + ": cannot be written");
    csv << "spots,greedy_coverage_validation,paper_cost_validation\n";
    for (std::size_t k = 0; k < greedy.size(); ++k) {
      csv << k + 1 << ',' << fixed(greedy[k], 5) << ',' << fixed(paper[k], 5) << '\n';
    }
  }
  std::ostringstream script;
  script << "set terminal pngcairo size 1000,650\nset output '" << png_path << "'\n"
         << "set datafile separator ','\nset key bottom right\nset grid\nset logscale x\n"
         << "set xlabel 'number of spots'\nset ylabel 'detection probability (validation set)'\n"
         << "set yrange [0:1]\nset xrange [1:" << greedy.size() << "]\n"
         << "plot '" << csv_path << "' using 1:2 with lines lw 2 title 'maximum coverage (greedy order)', "
         << "'' using 1:3 with lines lw 2 title 'paper cost CF (top n)', "
         << "'-' with points pt 7 ps 1.5 title 'paper: 89 % with 20 of 254', "
         << "'-' with points pt 5 ps 1.5 title 'shipped table', "
         << "'-' with points pt 9 ps 1.8 title 'optimised table'\n"
         << kPaperSpots << ',' << kPaperDetection << "\ne\n"
         << reference_spots << ',' << reference.fraction() << "\ne\n"
         << spots << ',' << chosen.fraction() << "\ne\n";
  run_gnuplot(script.str(), png_path, csv_path);
}

void run_optimise(const OptimiseOptions& options) {
  const auto began = Clock::now();
  if (options.spots < 1 || options.spots > control::kMaxSpots) {
    refuse("--spots must lie in 1.." + std::to_string(control::kMaxSpots) + " (the spot table's limit)");
  }
  if (options.objective != "coverage" && options.objective != "paper" && options.objective != "min-spots") {
    refuse("--objective must be coverage, paper or min-spots");
  }
  if (!(options.p_thr > 0.0 && options.p_thr <= 1.0)) refuse("--p-thr must lie in (0, 1]");
  if (!fs::exists(fs::absolute(options.out_path).parent_path()))
    refuse(options.out_path + ": no such folder");
  if (!options.keep_path.empty()) {
    if (options.objective != "coverage") refuse("--keep extends a table by maximum coverage only");
    if (!options.curve_path.empty()) refuse("--curve starts from no spot; it is not drawn with --keep");
    if (!fs::exists(options.keep_path)) refuse(options.keep_path + ": no such spot table (--keep)");
  }
  // --keep: the kept table's spots stay; the new ones are chosen for the samples it does not detect. The
  // table is read and its size checked before the samples are drawn.
  std::vector<control::Spot> kept;
  const Problem problem = load_problem(options.common, [&](const Problem& loaded) {
    if (options.keep_path.empty()) return;
    kept = config::read_spot_table(options.keep_path, loaded.cell.cell.robot).spots;
    if (kept.size() + static_cast<std::size_t>(options.spots) >
        static_cast<std::size_t>(control::kMaxSpots)) {
      refuse(options.keep_path + " has " + std::to_string(kept.size()) + " spots: with --spots " +
             std::to_string(options.spots) + " the table would exceed " + std::to_string(control::kMaxSpots));
    }
  });
  const auto& robot = problem.cell.cell.robot;
  std::vector<Sample> to_cover = problem.optimisation;
  if (!options.keep_path.empty()) {
    const DetectionMatrix kept_matrix =
        detection(problem, kept, problem.optimisation, options.common.threads, "");
    to_cover.clear();
    for (int s = 0; s < kept_matrix.samples(); ++s) {
      bool seen = false;
      for (int n = 0; n < kept_matrix.nodes() && !seen; ++n) seen = kept_matrix.detects(n, s);
      if (!seen) to_cover.push_back(problem.optimisation[static_cast<std::size_t>(s)]);
    }
    std::cerr << "placement: keeping the " << kept.size() << " spots of " << options.keep_path
              << ", which detect " << problem.optimisation.size() - to_cover.size() << " of "
              << problem.optimisation.size() << " samples; choosing " << options.spots
              << " more for the other " << to_cover.size() << "\n";
    if (to_cover.empty()) refuse("the kept table already detects every sample of the optimisation set");
  }
  const double range_m = problem.cell.cell.detection.max_range;
  const std::vector<placement::CandidateNode> nodes =
      placement::generate_candidate_nodes(robot, problem.setup, range_m);
  const std::vector<control::Spot> node_spots = placement::node_spots(nodes);
  if (static_cast<int>(nodes.size()) < options.spots) {
    refuse("only " + std::to_string(nodes.size()) + " candidate nodes for " + std::to_string(options.spots) +
           " spots");
  }
  std::cerr << "placement: " << nodes.size() << " candidate nodes on " << problem.setup.regions.size()
            << " regions, " << problem.optimisation.size() << " + " << problem.validation.size()
            << " samples\n";

  const auto matrix_began = Clock::now();
  const DetectionMatrix matrix =
      detection(problem, node_spots, to_cover, options.common.threads, "detection matrix");
  const double matrix_s = seconds_since(matrix_began);
  const double all_nodes_detection =
      static_cast<double>(placement::covered_samples(matrix, all_of(matrix.nodes()))) / matrix.samples();
  const double out_of_range = out_of_range_fraction(problem, to_cover);
  std::cerr << "placement: detection matrix " << matrix.nodes() << " x " << matrix.samples() << " in "
            << fixed(matrix_s, 2) << " s; all nodes together detect " << percent(all_nodes_detection)
            << "; in " << percent(out_of_range)
            << " of the samples the person is beyond the range from every link\n";

  Selection selection;
  nlohmann::json extra = nlohmann::json::object();
  if (options.objective == "paper") {
    selection = placement::top_n_paper(matrix, options.spots);
  } else if (options.objective == "coverage") {
    const Selection greedy = placement::greedy_coverage(matrix, options.spots);
    std::cerr << "placement: greedy detects " << greedy.objective << " samples, bound " << greedy.bound
              << "; integer program (CBC, at most " << options.time_limit_s << " s)\n";
    selection = placement::ilp_coverage(matrix, options.spots, greedy,
                                        {options.time_limit_s, options.common.threads});
    extra["greedy"] = {{"objective", greedy.objective},
                       {"bound", greedy.bound},
                       {"gap", greedy.gap},
                       {"detection_optimisation", greedy.objective / matrix.samples()},
                       {"time_s", greedy.time_s}};
  } else {
    selection = placement::ilp_min_spots(matrix, options.p_thr, options.spots,
                                         {options.time_limit_s, options.common.threads});
    if (selection.nodes.empty()) {
      refuse("no " + std::to_string(options.spots) + " spots or fewer reach --p-thr " +
                 fixed(options.p_thr, 3) + " on the optimisation set (all nodes: " +
                 percent(static_cast<double>(placement::covered_samples(matrix, all_of(matrix.nodes()))) /
                         matrix.samples()) +
                 ")",
             kExitFailure);
    }
  }

  // The table as written (rounded to 0.1 mm) is what the figures are measured on.
  std::vector<control::Spot> chosen = kept;
  for (const int n : selection.nodes) chosen.push_back(node_spots[static_cast<std::size_t>(n)]);
  std::ostringstream command;
  command << "cellguard placement optimise";
  if (!kept.empty()) command << " --keep " << fs::path(options.keep_path).filename().string();
  command << " --spots " << options.spots << " --objective " << options.objective;
  if (options.objective == "min-spots") command << " --p-thr " << options.p_thr;
  std::ostringstream sets;
  sets << "--samples " << options.common.samples << " --validation " << options.common.validation
       << " --seed " << options.common.seed;
  if (!options.common.setup_path.empty())
    sets << " --setup " << fs::path(options.common.setup_path).filename().string();
  if (!options.common.task_scenarios.empty()) {
    sets << " --tasks";
    for (const std::string& scenario : options.common.task_scenarios)
      sets << ' ' << fs::path(scenario).filename().string();
  }
  sets << " --out " << fs::path(options.out_path).filename().string();
  const std::string method = options.objective == "coverage" ? "maximum coverage solved exactly (CBC)"
                             : options.objective == "paper"
                                 ? "the paper's cost CF (top n)"
                                 : "fewest spots for the detection threshold (CBC)";
  std::vector<std::string> header{
      "Made by `" + command.str(),
      "  " + sets.str() + "` (docs/placement.md):",
      "  " +
          (kept.empty() ? std::string()
                        : "the " + std::to_string(kept.size()) + " spots of " +
                              fs::path(options.keep_path).filename().string() + " and ") +
          std::to_string(selection.nodes.size()) + " of " + std::to_string(nodes.size()) +
          " candidate nodes of " + fs::path(problem.setup_path).filename().string() + ", " + method + ".",
  };
  {
    std::ofstream out(options.out_path);
    if (!out) refuse(options.out_path + ": cannot be written");
    out << placement::spot_table_yaml(robot, chosen, header, kept.size());
  }
  const control::SpotTable written = config::read_spot_table(options.out_path, robot);
  const TableFigures chosen_optimisation =
      table_figures(problem, written.spots, problem.optimisation, options.common.threads);
  const TableFigures validation =
      table_figures(problem, written.spots, problem.validation, options.common.threads);
  const TableFigures reference_optimisation =
      table_figures(problem, problem.cell.cell.spots.spots, problem.optimisation, options.common.threads);
  const TableFigures reference_validation =
      table_figures(problem, problem.cell.cell.spots.spots, problem.validation, options.common.threads);

  // The figures go into the header too, so the table says what it was measured to do.
  const auto ci = validation.ci95();
  header.push_back("Detection probability (at least one spot meets the person): optimisation set " +
                   percent(chosen_optimisation.fraction()) + ",");
  header.push_back("  validation set " + percent(validation.fraction()) + " (95 % CI " + percent(ci[0]) +
                   " - " + percent(ci[1]) + "), gap to the optimum " + percent(selection.gap, 2) + ";");
  header.push_back("  the configured table " + fs::path(problem.cell.spots_path).filename().string() +
                   " on the same sets: " + percent(reference_optimisation.fraction()) + " / " +
                   percent(reference_validation.fraction()) + ".");
  {
    std::ofstream out(options.out_path);
    out << placement::spot_table_yaml(robot, chosen, header, kept.size());
  }

  nlohmann::json report = figures_json(chosen_optimisation, validation);
  report["objective_name"] = options.objective;
  report["objective"] = selection.objective;
  report["bound"] = selection.bound;
  report["gap"] = selection.gap;
  report["proven_optimal"] = selection.proven_optimal;
  report["spots"] = chosen.size();
  report["nodes"] = nodes.size();
  report["samples"] = static_cast<int>(problem.optimisation.size());
  report["validation"] = validation.samples;
  report["seed"] = options.common.seed;
  report["time_matrix_s"] = matrix_s;
  report["time_solve_s"] = selection.time_s;
  report["time_solve_cpu_s"] = selection.cpu_time_s;
  report["paper_detection"] = kPaperDetection;
  report["detection_all_nodes"] = all_nodes_detection;
  report["out_of_range"] = out_of_range;
  report["chosen_nodes"] = selection.nodes;
  if (!kept.empty()) {
    report["kept"] = {{"table", options.keep_path},
                      {"spots", kept.size()},
                      {"samples_left", static_cast<int>(to_cover.size())}};
  }
  report["reference"] = figures_json(reference_optimisation, reference_validation);
  report["reference"]["table"] = problem.cell.spots_path;
  report["reference"]["spots"] = problem.cell.cell.spots.spots.size();
  for (auto& [key, value] : extra.items()) report[key] = value;

  if (!options.curve_path.empty()) {
    const DetectionMatrix all_validation =
        detection(problem, node_spots, problem.validation, options.common.threads, "validation matrix");
    write_curve(options.curve_path, matrix, all_validation, reference_validation,
                static_cast<int>(problem.cell.cell.spots.spots.size()), validation, options.spots);
    report["curve"] = options.curve_path;
  }
  report["time_s"] = seconds_since(began);
  if (!options.report_path.empty()) {
    std::ofstream out(options.report_path);
    if (!out) refuse(options.report_path + ": cannot be written");
    out << report.dump(2) << '\n';
  }
  std::cout << "placement: " << chosen.size() << " spots of " << nodes.size() << " nodes ("
            << options.objective << ") -> " << options.out_path << "\n  detection: optimisation "
            << percent(chosen_optimisation.fraction()) << ", validation " << percent(validation.fraction())
            << " (95 % CI " << percent(ci[0]) << " - " << percent(ci[1]) << ")\n  configured table ("
            << problem.cell.cell.spots.spots.size() << " spots): optimisation "
            << percent(reference_optimisation.fraction()) << ", validation "
            << percent(reference_validation.fraction()) << "; the paper: " << percent(kPaperDetection, 0)
            << " with 20 spots\n  objective " << selection.objective << ", bound " << selection.bound
            << ", gap " << percent(selection.gap, 2) << (selection.proven_optimal ? " (optimal)" : "")
            << "; matrix " << fixed(matrix_s, 2) << " s, solver " << fixed(selection.time_s, 2) << " s (CPU "
            << fixed(selection.cpu_time_s, 2) << " s), total " << fixed(report["time_s"].get<double>(), 1)
            << " s\n";
}

nlohmann::json plan_figure_json(const placement::PlanFigure& f) {
  return {{"spots", f.spots},
          {"detected", f.detected},
          {"samples", f.samples},
          {"detection", f.fraction},
          {"lower95", f.lower95}};
}

// Detection against the number of spots (the greedy order's prefixes) on the far and the close validation
// sets, with the target and the planned table; the data beside the PNG as CSV.
void write_plan_curve(const std::string& png_path, const std::vector<placement::PlanFigure>& far,
                      const std::vector<placement::PlanFigure>& close, double target,
                      const placement::PlanFigure& chosen) {
  const std::string csv_path = fs::path(png_path).replace_extension(".csv").string();
  {
    std::ofstream csv(csv_path);
    if (!csv) refuse(csv_path + ": cannot be written");
    csv << "spots,far_detection,far_lower95,close_detection,close_lower95\n";
    for (std::size_t k = 0; k < far.size(); ++k) {
      csv << far[k].spots << ',' << fixed(far[k].fraction, 5) << ',' << fixed(far[k].lower95, 5) << ','
          << (k < close.size() ? fixed(close[k].fraction, 5) : "") << ','
          << (k < close.size() ? fixed(close[k].lower95, 5) : "") << '\n';
    }
  }
  std::ostringstream script;
  script << "set terminal pngcairo size 1000,650\nset output '" << png_path << "'\n"
         << "set datafile separator ','\nset key bottom right\nset grid\n"
         << "set xlabel 'number of spots (greedy order of maximum coverage)'\n"
         << "set ylabel 'detection probability (validation set)'\n"
         << "set yrange [0:1]\nset xrange [1:" << std::max<std::size_t>(far.size(), 2) << "]\n"
         << "plot '" << csv_path << "' using 1:2 with lines lw 2 title 'far set', "
         << "'' using 1:3 with lines dt 2 title 'far set, lower 95 % bound', "
         << "'' using 1:4 with lines lw 2 title 'close set', "
         << "'' using 1:5 with lines dt 2 title 'close set, lower 95 % bound', " << target
         << " with lines lw 1 title 'target', "
         << "'-' with points pt 9 ps 1.8 title 'planned table (on the target set)'\n"
         << chosen.spots << ',' << chosen.fraction << "\ne\n";
  run_gnuplot(script.str(), png_path, csv_path);
}

void run_plan(const PlanOptions& options) {
  const auto began = Clock::now();
  if (!(options.target > 0.0 && options.target < 1.0)) refuse("--target must lie in (0, 1)");
  if (options.max_spots < 1 || options.max_spots > control::kMaxSpots) {
    refuse("--max-spots must lie in 1.." + std::to_string(control::kMaxSpots) + " (the spot table's limit)");
  }
  if (!fs::exists(fs::absolute(options.out_path).parent_path()))
    refuse(options.out_path + ": no such folder");
  if (options.target_set != "far" && options.target_set != "close" && options.target_set != "both")
    refuse("--target-set must be far, close or both");
  // The far set (--setup) and the close set (--close-setup, its robot in the tasks' poses with --tasks).
  CommonOptions far_options = options.common;
  far_options.task_scenarios.clear();
  const Problem far = load_problem(far_options);
  CommonOptions close_options = options.common;
  close_options.setup_path =
      options.close_setup_path.empty()
          ? (fs::path(options.common.config_path).parent_path() / "placement" / "irb140-close.yaml").string()
          : options.close_setup_path;
  if (!fs::exists(close_options.setup_path))
    refuse(close_options.setup_path + ": no such placement set-up (see --close-setup)");
  const Problem close = load_problem(close_options);
  // The nodes of the target set's set-up (both: of both), chosen on its optimisation set (both: the two
  // side by side) and judged on its validation set. A close approach is detected only near the robot's
  // surface (Sample::close), so the close set's detection settings serve both kinds of sample.
  const bool far_nodes = options.target_set != "close";
  const bool close_nodes = options.target_set != "far";
  const auto& robot = far.cell.cell.robot;
  const double range_m = far.cell.cell.detection.max_range;
  std::vector<placement::CandidateNode> nodes;
  if (far_nodes) nodes = placement::generate_candidate_nodes(robot, far.setup, range_m);
  if (close_nodes) {
    for (const placement::CandidateNode& node :
         placement::generate_candidate_nodes(robot, close.setup, range_m))
      nodes.push_back(node);
  }
  const std::vector<control::Spot> node_spots = placement::node_spots(nodes);
  const auto samples_of = [&](const std::vector<Sample>& far_samples,
                              const std::vector<Sample>& close_samples) {
    std::vector<Sample> samples;
    if (far_nodes) samples = far_samples;
    if (close_nodes) samples.insert(samples.end(), close_samples.begin(), close_samples.end());
    return samples;
  };
  const std::vector<Sample> target_optimisation = samples_of(far.optimisation, close.optimisation);
  const std::vector<Sample> target_validation = samples_of(far.validation, close.validation);
  std::cerr << "placement: " << nodes.size() << " candidate nodes, " << target_optimisation.size() << " + "
            << target_validation.size() << " samples (" << options.target_set << " set)\n";
  const DetectionMatrix optimisation =
      detection(close, node_spots, target_optimisation, options.common.threads, "optimisation matrix");
  const DetectionMatrix validation =
      detection(close, node_spots, target_validation, options.common.threads, "validation matrix");
  const DetectionMatrix far_validation =
      detection(far, node_spots, far.validation, options.common.threads, "far validation matrix");
  const DetectionMatrix close_validation =
      detection(close, node_spots, close.validation, options.common.threads, "close validation matrix");

  const placement::PlanResult plan =
      placement::plan_smallest(optimisation, validation, options.target, options.max_spots,
                               {options.time_limit_s, options.common.threads});
  // The far and the close set's curves, for the same greedy order.
  const std::vector<int> order = placement::greedy_order(optimisation);
  const auto curve_on = [&](const DetectionMatrix& matrix) {
    std::vector<placement::PlanFigure> curve;
    const std::vector<int> counts =
        placement::prefix_detected(matrix, order, static_cast<int>(plan.greedy.size()));
    for (std::size_t k = 0; k < counts.size(); ++k) {
      curve.push_back(placement::make_figure(static_cast<int>(k + 1), counts[k], matrix.samples()));
    }
    return curve;
  };
  const std::vector<placement::PlanFigure> far_curve_figures = curve_on(far_validation);
  const std::vector<placement::PlanFigure> close_curve_figures = curve_on(close_validation);

  std::vector<control::Spot> chosen;
  for (const int n : plan.selection.nodes) chosen.push_back(node_spots[static_cast<std::size_t>(n)]);
  std::ostringstream command;
  command << "cellguard placement plan --target " << options.target << " --max-spots " << options.max_spots
          << " --samples " << options.common.samples << " --validation " << options.common.validation
          << " --seed " << options.common.seed;
  if (options.target_set != "far") command << " --target-set " << options.target_set;
  if (!options.common.setup_path.empty())
    command << " --setup " << fs::path(options.common.setup_path).filename().string();
  if (!options.close_setup_path.empty())
    command << " --close-setup " << fs::path(options.close_setup_path).filename().string();
  if (!options.common.task_scenarios.empty()) {
    command << " --tasks";
    for (const std::string& scenario : options.common.task_scenarios)
      command << ' ' << fs::path(scenario).filename().string();
  }
  std::vector<std::string> header{
      "Made by `" + command.str() + "`",
      "  (docs/placement.md, \"Planning\"):",
      "  " + std::to_string(chosen.size()) + " of " + std::to_string(nodes.size()) + " candidate nodes of " +
          (far_nodes ? fs::path(far.setup_path).filename().string() : std::string()) +
          (far_nodes && close_nodes ? " and " : "") +
          (close_nodes ? fs::path(close.setup_path).filename().string() : std::string()) + ", the " +
          (plan.reached ? "smallest table found that reaches the target"
                        : "best table, short of the target") +
          ".",
  };
  {
    std::ofstream out(options.out_path);
    if (!out) refuse(options.out_path + ": cannot be written");
    out << placement::spot_table_yaml(robot, chosen, header);
  }
  // The figures of the table as written (positions rounded to 0.1 mm).
  const control::SpotTable written = config::read_spot_table(options.out_path, robot);
  const TableFigures far_figures = table_figures(far, written.spots, far.validation, options.common.threads);
  const TableFigures close_figures =
      table_figures(close, written.spots, close.validation, options.common.threads);
  const auto far_ci = far_figures.ci95();
  const auto close_ci = close_figures.ci95();
  const TableFigures target_figures =
      table_figures(close, written.spots, target_validation, options.common.threads);
  const auto target_ci = target_figures.ci95();
  const bool reached = target_ci[0] >= options.target;
  header.push_back("Detection on the validation set: far " + percent(far_figures.fraction()) + " (95 % CI " +
                   percent(far_ci[0]) + " - " + percent(far_ci[1]) + "), close " +
                   percent(close_figures.fraction()) + " (" + percent(close_ci[0]) + " - " +
                   percent(close_ci[1]) + ");");
  header.push_back("  on the target set (" + options.target_set + ") " + percent(target_figures.fraction()) +
                   " (" + percent(target_ci[0]) + " - " + percent(target_ci[1]) + "): the target " +
                   percent(options.target, 2) + " (lower bound) " + (reached ? "reached" : "not reached") +
                   ".");
  {
    std::ofstream out(options.out_path);
    out << placement::spot_table_yaml(robot, chosen, header);
  }

  nlohmann::json report;
  report["target"] = options.target;
  report["target_set"] = options.target_set;
  report["max_spots"] = options.max_spots;
  report["reached"] = reached;
  report["spots"] = chosen.size();
  report["table"] = options.out_path;
  report["chosen_nodes"] = plan.selection.nodes;
  report["far"] = {{"detection_validation", far_figures.fraction()},
                   {"ci95", {far_ci[0], far_ci[1]}},
                   {"setup", far.setup_path}};
  report["close"] = {{"detection_validation", close_figures.fraction()},
                     {"ci95", {close_ci[0], close_ci[1]}},
                     {"setup", close.setup_path}};
  nlohmann::json far_curve = nlohmann::json::array();
  for (const placement::PlanFigure& f : far_curve_figures) far_curve.push_back(plan_figure_json(f));
  nlohmann::json close_json = nlohmann::json::array();
  for (const placement::PlanFigure& f : close_curve_figures) close_json.push_back(plan_figure_json(f));
  nlohmann::json refined = nlohmann::json::array();
  for (const placement::PlanFigure& f : plan.refined) refined.push_back(plan_figure_json(f));
  report["curve"] = {{"order", "greedy maximum coverage on the optimisation set"},
                     {"far", far_curve},
                     {"close", close_json}};
  report["refined"] = refined;
  report["nodes"] = nodes.size();
  report["target_detection_validation"] = target_figures.fraction();
  report["target_ci95"] = {target_ci[0], target_ci[1]};
  report["samples"] = static_cast<int>(target_optimisation.size());
  report["validation"] = static_cast<int>(target_validation.size());
  report["seed"] = options.common.seed;
  if (!options.curve_path.empty()) {
    write_plan_curve(options.curve_path, far_curve_figures, close_curve_figures, options.target,
                     placement::figure_of(validation, plan.selection.nodes));
    report["curve"]["png"] = options.curve_path;
  }
  report["time_s"] = seconds_since(began);
  if (!options.report_path.empty()) {
    std::ofstream out(options.report_path);
    if (!out) refuse(options.report_path + ": cannot be written");
    out << report.dump(2) << '\n';
  }
  std::cout << "placement plan: " << chosen.size() << " spots -> " << options.out_path
            << "\n  validation: far " << percent(far_figures.fraction()) << " (95 % CI " << percent(far_ci[0])
            << " - " << percent(far_ci[1]) << "), close " << percent(close_figures.fraction()) << " ("
            << percent(close_ci[0]) << " - " << percent(close_ci[1]) << ")\n  target "
            << percent(options.target, 2) << " (lower bound): "
            << (reached ? "reached"
                        : "NOT reached; this is the best table of at most " +
                              std::to_string(options.max_spots) + " spots")
            << "; " << fixed(report["time_s"].get<double>(), 1) << " s\n";
}

void run_evaluate(const EvaluateOptions& options) {
  const auto began = Clock::now();
  if (!fs::exists(options.table_path)) refuse(options.table_path + ": no such spot table");
  const Problem problem = load_problem(options.common);
  const control::SpotTable table = config::read_spot_table(options.table_path, problem.cell.cell.robot);
  const TableFigures optimisation =
      table_figures(problem, table.spots, problem.optimisation, options.common.threads);
  const TableFigures validation =
      table_figures(problem, table.spots, problem.validation, options.common.threads);
  if (options.json) {
    nlohmann::json report = figures_json(optimisation, validation);
    report["objective_name"] = "coverage";
    report["objective"] = optimisation.detected;
    report["gap"] = nullptr;  // no optimum is sought
    report["nodes"] = table.spots.size();
    report["spots"] = table.spots.size();
    report["samples"] = optimisation.samples;
    report["validation"] = validation.samples;
    report["seed"] = options.common.seed;
    report["paper_detection"] = kPaperDetection;
    report["table"] = options.table_path;
    report["time_s"] = seconds_since(began);
    std::cout << report.dump(2) << '\n';
    return;
  }
  const auto ci = validation.ci95();
  std::cout << options.table_path << ": " << table.spots.size() << " spots; detection: optimisation set "
            << percent(optimisation.fraction()) << " (" << optimisation.detected << '/'
            << optimisation.samples << "), validation set " << percent(validation.fraction()) << " ("
            << validation.detected << '/' << validation.samples << ", 95 % CI " << percent(ci[0]) << " - "
            << percent(ci[1]) << "); the paper: " << percent(kPaperDetection, 0) << " with 20 spots\n";
}

void add_common_options(CLI::App* command, CommonOptions& options) {
  options.config_path = config::default_config_path();
  command->add_option("--config", options.config_path, "cell configuration file (robot, range)")
      ->capture_default_str();
  command->add_option(
      "--setup", options.setup_path,
      "placement set-up: node regions and person region (default: placement/irb140.yaml beside "
      "the configuration)");
  command->add_option("--samples", options.samples, "samples of the optimisation set")->capture_default_str();
  command->add_option("--validation", options.validation, "samples of the validation set")
      ->capture_default_str();
  command->add_option("--seed", options.seed, "seed of both sample sets")->capture_default_str();
  command->add_option("--tasks", options.task_scenarios,
                      "scenario files: the close approaches (person.close_reach of the set-up) put the robot "
                      "in their tasks' poses, every 0.1 s of one cycle, instead of uniform joints");
  command
      ->add_option("--threads", options.threads,
                   "threads for the detection matrices and the solver (0: every core)")
      ->capture_default_str();
}

}  // namespace

void add_placement_command(CLI::App& app) {
  CLI::App* placement = app.add_subcommand("placement", "spot placement: choose and evaluate spot tables");
  placement->require_subcommand(1);

  auto optimise = std::make_shared<OptimiseOptions>();
  CLI::App* optimise_command = placement->add_subcommand(
      "optimise", "choose N spots from the candidate nodes and write the spot table");
  optimise_command->add_option("--spots", optimise->spots, "number of spots (min-spots: at most this many)")
      ->required();
  optimise_command->add_option("--objective", optimise->objective, "coverage, paper or min-spots")
      ->capture_default_str();
  optimise_command
      ->add_option("--p-thr", optimise->p_thr, "min-spots: detection probability to reach (eq. 13)")
      ->capture_default_str();
  optimise_command->add_option("--time-limit", optimise->time_limit_s, "s for the integer program")
      ->capture_default_str();
  optimise_command->add_option("--out", optimise->out_path, "spot table to write (cellguard-spots/1)")
      ->required();
  optimise_command->add_option("--report", optimise->report_path, "report to write (JSON)");
  optimise_command->add_option(
      "--keep", optimise->keep_path,
      "spot table to extend: its spots stay as they are (ids, channels, calibrations) "
      "and --spots more are chosen for the samples it does not detect");
  optimise_command->add_option("--curve", optimise->curve_path,
                               "PNG of detection against the number of spots (and a CSV beside it)");
  add_common_options(optimise_command, optimise->common);
  optimise_command->callback([optimise] { run_optimise(*optimise); });

  auto plan = std::make_shared<PlanOptions>();
  CLI::App* plan_command = placement->add_subcommand(
      "plan", "the smallest table whose detection on the validation set reaches a target (lower 95 % bound)");
  plan_command->add_option("--target", plan->target, "detection probability to reach, lower 95 % bound")
      ->required();
  plan_command
      ->add_option("--target-set", plan->target_set,
                   "the set the nodes come from and the target is judged on: far (--setup), close "
                   "(--close-setup) or both (their nodes, and their samples side by side)")
      ->capture_default_str();
  plan_command->add_option("--max-spots", plan->max_spots, "at most this many spots")->capture_default_str();
  plan_command->add_option("--out", plan->out_path, "spot table to write (cellguard-spots/1)")->required();
  plan_command->add_option("--report", plan->report_path,
                           "report to write (JSON): the table's figures and the curve of detection against "
                           "the number of spots, far and close sets");
  plan_command->add_option("--curve", plan->curve_path,
                           "PNG of the far and close curves (and a CSV beside it; gnuplot)");
  plan_command->add_option(
      "--close-setup", plan->close_setup_path,
      "placement set-up of the close set (default: placement/irb140-close.yaml beside the configuration)");
  plan_command->add_option("--time-limit", plan->time_limit_s, "s for each integer program")
      ->capture_default_str();
  add_common_options(plan_command, plan->common);
  plan_command->callback([plan] { run_plan(*plan); });

  auto evaluate = std::make_shared<EvaluateOptions>();
  CLI::App* evaluate_command = placement->add_subcommand(
      "evaluate", "detection of a spot table on the optimisation and validation sets");
  evaluate_command->add_option("table", evaluate->table_path, "spot table (cellguard-spots/1)")->required();
  evaluate_command->add_flag("--json", evaluate->json, "the figures as JSON");
  add_common_options(evaluate_command, evaluate->common);
  evaluate_command->callback([evaluate] { run_evaluate(*evaluate); });
}

}  // namespace cellguard::tools
