// The integer programs of the placement, solved by CBC. Kept out of the headers: only this file sees CBC.
#include <coin/Cbc_C_Interface.h>
#include <coin/CoinFinite.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "tools/placement/selection.hpp"

namespace cellguard::placement {

namespace {

// Coverage written on the samples that some node detects, samples detected by the same nodes merged into
// one weighted group, and nodes that another node dominates (detects a superset of its samples) removed:
// neither changes the optimum, both shrink the program CBC sees by an order of magnitude.
struct ReducedCoverage {
  std::vector<int> kept;         // original index of each kept node
  std::vector<int> replacement;  // per original node: a kept node that detects at least its samples
  std::vector<std::vector<int>> group_nodes;  // per group: kept-node positions (into `kept`)
  std::vector<double> group_weight;           // samples in the group
};

bool is_subset(std::span<const std::uint64_t> a, std::span<const std::uint64_t> b) {
  for (std::size_t w = 0; w < a.size(); ++w) {
    if ((a[w] & ~b[w]) != 0) return false;
  }
  return true;
}

ReducedCoverage reduce(const DetectionMatrix& matrix) {
  const int nodes = matrix.nodes();
  std::vector<int> dominator(static_cast<std::size_t>(nodes), -1);
  for (int a = 0; a < nodes; ++a) {
    for (int b = 0; b < nodes && dominator[static_cast<std::size_t>(a)] < 0; ++b) {
      if (a == b || !is_subset(matrix.row(a), matrix.row(b))) continue;
      // Equal rows: the lower index stays.
      if (b < a || !is_subset(matrix.row(b), matrix.row(a))) dominator[static_cast<std::size_t>(a)] = b;
    }
  }
  ReducedCoverage reduced;
  std::vector<int> position(static_cast<std::size_t>(nodes), -1);
  for (int n = 0; n < nodes; ++n) {
    if (dominator[static_cast<std::size_t>(n)] < 0) {
      position[static_cast<std::size_t>(n)] = static_cast<int>(reduced.kept.size());
      reduced.kept.push_back(n);
    }
  }
  reduced.replacement.resize(static_cast<std::size_t>(nodes));
  for (int n = 0; n < nodes; ++n) {
    int r = n;
    while (dominator[static_cast<std::size_t>(r)] >= 0) r = dominator[static_cast<std::size_t>(r)];
    reduced.replacement[static_cast<std::size_t>(n)] = r;
  }
  std::map<std::vector<int>, double> groups;
  std::vector<int> detecting;
  for (int s = 0; s < matrix.samples(); ++s) {
    detecting.clear();
    for (std::size_t k = 0; k < reduced.kept.size(); ++k) {
      if (matrix.detects(reduced.kept[k], s)) detecting.push_back(static_cast<int>(k));
    }
    if (!detecting.empty()) groups[detecting] += 1.0;
  }
  for (const auto& [members, weight] : groups) {
    reduced.group_nodes.push_back(members);
    reduced.group_weight.push_back(weight);
  }
  return reduced;
}

struct CbcDeleter {
  void operator()(Cbc_Model* model) const { Cbc_deleteModel(model); }
};
using CbcModel = std::unique_ptr<Cbc_Model, CbcDeleter>;

// Columns: y (one per kept node, binary), then z (one per group, [0, 1], objective -weight when
// `coverage_objective`, else 0; y then costs 1). Rows: z_g - sum_{i in g} y_i <= 0 per group.
CbcModel build_model(const ReducedCoverage& reduced, bool coverage_objective, SolverLimits limits) {
  const int y_count = static_cast<int>(reduced.kept.size());
  const int z_count = static_cast<int>(reduced.group_nodes.size());
  std::vector<std::vector<int>> y_rows(static_cast<std::size_t>(y_count));
  for (int g = 0; g < z_count; ++g) {
    for (const int k : reduced.group_nodes[static_cast<std::size_t>(g)])
      y_rows[static_cast<std::size_t>(k)].push_back(g);
  }
  std::vector<CoinBigIndex> start{0};
  std::vector<int> index;
  std::vector<double> value, lower, upper, objective;
  for (int k = 0; k < y_count; ++k) {
    for (const int g : y_rows[static_cast<std::size_t>(k)]) {
      index.push_back(g);
      value.push_back(-1.0);
    }
    start.push_back(static_cast<CoinBigIndex>(index.size()));
    lower.push_back(0.0);
    upper.push_back(1.0);
    objective.push_back(coverage_objective ? 0.0 : 1.0);
  }
  for (int g = 0; g < z_count; ++g) {
    index.push_back(g);
    value.push_back(1.0);
    start.push_back(static_cast<CoinBigIndex>(index.size()));
    lower.push_back(0.0);
    upper.push_back(1.0);
    objective.push_back(coverage_objective ? -reduced.group_weight[static_cast<std::size_t>(g)] : 0.0);
  }
  const std::vector<double> row_lower(static_cast<std::size_t>(z_count), -COIN_DBL_MAX);
  const std::vector<double> row_upper(static_cast<std::size_t>(z_count), 0.0);
  CbcModel model(Cbc_newModel());
  Cbc_loadProblem(model.get(), y_count + z_count, z_count, start.data(), index.data(), value.data(),
                  lower.data(), upper.data(), objective.data(), row_lower.data(), row_upper.data());
  for (int k = 0; k < y_count; ++k) Cbc_setInteger(model.get(), k);
  Cbc_setObjSense(model.get(), 1.0);
  Cbc_setLogLevel(model.get(), 0);
  // Measured on the IRB 140's programs (docs/placement.md): preprocessing and cut generation spend minutes on
  // these covering rows and tighten little, the heuristics find nothing better than the greedy start;
  // branch and bound alone proves the optimum 2-10 times sooner. The root LP's presolve (inside Clp 1.17's
  // "idiot" crash) can crash with a segmentation fault on them; without both the simplex solves the root.
  for (const char* option : {"preprocess", "cuts", "heuristics", "presolve"}) {
    Cbc_setParameter(model.get(), option, "off");
  }
  Cbc_setParameter(model.get(), "idiot", "0");
  // The time limit is the wall clock's, as the target is: CBC's default counts CPU time, which on a busy
  // machine lets the solver run far longer than asked.
  Cbc_setParameter(model.get(), "timeMode", "elapsed");
  Cbc_setMaximumSeconds(model.get(), limits.time_limit_s);
  // CBC's deterministic parallel mode (100 + threads) explores the tree in synchronised rounds: the same
  // selection for any load, and on the IRB 140's programs 1.3-1.8 times sooner on two cores than one.
  const int threads = resolved_threads(limits.threads);
  if (threads > 1) Cbc_setParameter(model.get(), "threads", std::to_string(100 + threads).c_str());
  return model;
}

void add_spot_limit(Cbc_Model* model, int y_count, int spots) {
  std::vector<int> columns(static_cast<std::size_t>(y_count));
  for (int k = 0; k < y_count; ++k) columns[static_cast<std::size_t>(k)] = k;
  const std::vector<double> ones(static_cast<std::size_t>(y_count), 1.0);
  Cbc_addRow(model, "spots", y_count, columns.data(), ones.data(), 'L', spots);
}

// A complete start (y and z) from original node indices, mapped onto the kept nodes.
void set_start(Cbc_Model* model, const ReducedCoverage& reduced, std::span<const int> nodes) {
  std::vector<double> y(reduced.kept.size(), 0.0);
  for (const int n : nodes) {
    const int kept = reduced.replacement[static_cast<std::size_t>(n)];
    const auto it = std::find(reduced.kept.begin(), reduced.kept.end(), kept);
    y[static_cast<std::size_t>(it - reduced.kept.begin())] = 1.0;
  }
  std::vector<int> columns;
  std::vector<double> values;
  for (std::size_t k = 0; k < y.size(); ++k) {
    columns.push_back(static_cast<int>(k));
    values.push_back(y[k]);
  }
  for (std::size_t g = 0; g < reduced.group_nodes.size(); ++g) {
    const bool covered = std::any_of(reduced.group_nodes[g].begin(), reduced.group_nodes[g].end(),
                                     [&](int k) { return y[static_cast<std::size_t>(k)] > 0.5; });
    columns.push_back(static_cast<int>(y.size() + g));
    values.push_back(covered ? 1.0 : 0.0);
  }
  Cbc_setMIPStartI(model, static_cast<int>(columns.size()), columns.data(), values.data());
}

std::vector<int> chosen_nodes(Cbc_Model* model, const ReducedCoverage& reduced) {
  std::vector<int> nodes;
  const double* solution = Cbc_getColSolution(model);
  if (solution == nullptr) return nodes;
  for (std::size_t k = 0; k < reduced.kept.size(); ++k) {
    if (solution[k] > 0.5) nodes.push_back(reduced.kept[k]);
  }
  return nodes;
}

}  // namespace

Selection ilp_coverage(const DetectionMatrix& matrix, int spots, const Selection& start,
                       SolverLimits limits) {
  const SolveTimer timer;
  const ReducedCoverage reduced = reduce(matrix);
  Selection selection;
  const int y_count = static_cast<int>(reduced.kept.size());
  if (y_count <= spots) {
    // Every useful node fits: take them all.
    selection.nodes = reduced.kept;
  } else {
    CbcModel model = build_model(reduced, true, limits);
    add_spot_limit(model.get(), y_count, spots);
    set_start(model.get(), reduced, start.nodes);
    // Every selection detects a whole number of samples, so a bound less than one sample above the best
    // selection proves it optimal: nodes that cannot beat it by a whole sample are pruned (exact, and it
    // spares the proof most of its nodes).
    Cbc_setParameter(model.get(), "increment", "0.999");
    Cbc_setAllowableGap(model.get(), 0.999);
    Cbc_solve(model.get());
    selection.nodes = chosen_nodes(model.get(), reduced);
    selection.bound = std::floor(-Cbc_getBestPossibleObjValue(model.get()) + 1e-6);
    selection.proven_optimal = Cbc_isProvenOptimal(model.get()) != 0;
  }
  // A start at least as good as what CBC returns is kept (CBC may stop early without improving on it).
  if (covered_samples(matrix, start.nodes) > covered_samples(matrix, selection.nodes))
    selection.nodes = start.nodes;
  // Fill up to `spots` with unused nodes: the table has the size asked for, the coverage cannot drop.
  for (int n = 0; n < matrix.nodes() && static_cast<int>(selection.nodes.size()) < spots; ++n) {
    if (std::find(selection.nodes.begin(), selection.nodes.end(), n) == selection.nodes.end())
      selection.nodes.push_back(n);
  }
  std::sort(selection.nodes.begin(), selection.nodes.end());
  selection.objective = covered_samples(matrix, selection.nodes);
  selection.bound = std::max(selection.bound, selection.objective);
  if (selection.bound <= selection.objective) selection.proven_optimal = true;
  selection.gap = (selection.bound - selection.objective) / std::max(selection.objective, 1e-9);
  timer.stop(selection);
  return selection;
}

Selection ilp_min_spots(const DetectionMatrix& matrix, double p_thr, int max_spots, SolverLimits limits) {
  const SolveTimer timer;
  const ReducedCoverage reduced = reduce(matrix);
  const double needed = std::ceil(p_thr * matrix.samples() - 1e-9);
  Selection selection;
  const int y_count = static_cast<int>(reduced.kept.size());
  CbcModel model = build_model(reduced, false, limits);
  add_spot_limit(model.get(), y_count, max_spots);
  std::vector<int> columns;
  for (std::size_t g = 0; g < reduced.group_weight.size(); ++g)
    columns.push_back(y_count + static_cast<int>(g));
  Cbc_addRow(model.get(), "detected", static_cast<int>(columns.size()), columns.data(),
             reduced.group_weight.data(), 'G', needed);
  // Greedy gives a feasible start when one within max_spots exists.
  std::vector<int> order = greedy_order(matrix);
  std::vector<int> prefix;
  for (const int n : order) {
    if (covered_samples(matrix, prefix) >= needed || static_cast<int>(prefix.size()) == max_spots) break;
    prefix.push_back(n);
  }
  if (covered_samples(matrix, prefix) >= needed) set_start(model.get(), reduced, prefix);
  Cbc_solve(model.get());
  if (Cbc_isProvenInfeasible(model.get()) == 0) {
    selection.nodes = chosen_nodes(model.get(), reduced);
    if (covered_samples(matrix, selection.nodes) < needed) selection.nodes.clear();
  }
  if (selection.nodes.empty() && covered_samples(matrix, prefix) >= needed) selection.nodes = prefix;
  std::sort(selection.nodes.begin(), selection.nodes.end());
  selection.objective = static_cast<double>(selection.nodes.size());
  selection.bound =
      selection.nodes.empty() ? 0.0 : std::ceil(Cbc_getBestPossibleObjValue(model.get()) - 1e-6);
  selection.bound = std::min(selection.bound, selection.objective);
  selection.proven_optimal = !selection.nodes.empty() && selection.bound >= selection.objective;
  selection.gap = (selection.objective - selection.bound) / std::max(selection.objective, 1e-9);
  timer.stop(selection);
  return selection;
}

}  // namespace cellguard::placement
