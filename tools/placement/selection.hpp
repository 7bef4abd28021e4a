#pragma once

#include <chrono>
#include <span>
#include <string>
#include <vector>

#include "tools/placement/detection_matrix.hpp"

// The objectives of the placement and the solvers that choose the nodes (paper Sec. III).
namespace cellguard::placement {

struct Selection {
  std::vector<int> nodes;  // chosen node indices, ascending
  double objective =
      0.0;             // the objective's value (coverage: samples detected; paper: CF(y); min-spots: spots)
  double bound = 0.0;  // the best value any selection can reach (upper for coverage, lower otherwise)
  double gap = 0.0;    // |bound - objective| / max(|objective|, 1e-9)
  bool proven_optimal = false;
  double time_s = 0.0;
  // The process's CPU time over the same span: on a machine shared with other work, the wall time alone
  // does not say how much the solver needed.
  double cpu_time_s = 0.0;
};

// Wall and CPU time of a solve, from construction to `stop`, written into the selection.
class SolveTimer {
 public:
  SolveTimer();
  void stop(Selection& selection) const;

 private:
  std::chrono::steady_clock::time_point wall_began_;
  double cpu_began_s_;
};

// Samples detected by at least one of the nodes.
int covered_samples(const DetectionMatrix& matrix, std::span<const int> nodes);

// The paper's cost CF(y), eqs. (11)-(12): sum over the nodes of sum over the samples of
// (max SDF on the person - y_i Q_i). Separable in y.
double paper_cost(const DetectionMatrix& matrix, std::span<const int> nodes);

// The `spots` nodes of largest sum_s Q_i: CF is separable, so these minimise it exactly (ties: lower index).
Selection top_n_paper(const DetectionMatrix& matrix, int spots);

// Maximum coverage by lazy greedy. The bound is the data-dependent one of submodular maximisation: for every
// greedy set S_j, OPT <= f(S_j) + the sum of the `spots` largest marginal gains over S_j.
Selection greedy_coverage(const DetectionMatrix& matrix, int spots);

// The order in which greedy adds every node (the nodes that add nothing at the end, by index).
std::vector<int> greedy_order(const DetectionMatrix& matrix);

// The paper's order: nodes by descending sum_s Q_i.
std::vector<int> paper_order(const DetectionMatrix& matrix);

// What the integer programs may spend: wall-clock seconds, and threads for CBC's branch and bound (0: one
// per core). CBC runs them in its deterministic mode, so the selection does not depend on timing.
struct SolverLimits {
  double time_limit_s = 60.0;
  int threads = 1;
};

// Maximum coverage exactly, as an integer program solved by CBC, started from `start` (e.g. greedy's
// selection). Stops at the time limit with the best selection found and CBC's bound.
Selection ilp_coverage(const DetectionMatrix& matrix, int spots, const Selection& start, SolverLimits limits);

// Eq. (13): the fewest nodes (at most max_spots) that detect at least ceil(p_thr * samples) samples.
// Returns no nodes when that is infeasible.
Selection ilp_min_spots(const DetectionMatrix& matrix, double p_thr, int max_spots, SolverLimits limits);

}  // namespace cellguard::placement
