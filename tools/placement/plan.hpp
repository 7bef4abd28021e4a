#pragma once

#include <vector>

#include "tools/placement/detection_matrix.hpp"
#include "tools/placement/selection.hpp"

// `cellguard placement plan`: the smallest table whose detection on the validation set reaches a target.
namespace cellguard::placement {

// Detection of a selection on a sample set, with the lower end of its 95 % Clopper-Pearson interval.
struct PlanFigure {
  int spots = 0;
  int detected = 0;
  int samples = 0;
  double fraction = 0.0;
  double lower95 = 0.0;
};

struct PlanResult {
  Selection selection;              // the nodes of the table
  PlanFigure validation;            // its figures on the validation set
  bool reached = false;             // validation.lower95 >= target
  std::vector<PlanFigure> greedy;   // every prefix of the greedy order up to max_spots, on the validation set
  std::vector<PlanFigure> refined;  // the exact selections tried below the greedy answer, largest first
};

// Samples of `matrix` detected by the first k nodes of `order`, for k = 1 .. min(limit, order's size).
std::vector<int> prefix_detected(const DetectionMatrix& matrix, const std::vector<int>& order, int limit);

PlanFigure make_figure(int spots, int detected, int samples);
PlanFigure figure_of(const DetectionMatrix& validation, const std::vector<int>& nodes);

// Nodes are chosen on `optimisation` and judged on `validation` (the same nodes, another set of samples).
// First the greedy order of maximum coverage: the smallest prefix whose lower 95 % bound on validation
// reaches `target`. Then below it, the exact maximum coverage (CBC) of one spot fewer at a time, as long as
// it still reaches the target: the first size whose optimum misses it ends the search. When no prefix up
// to max_spots reaches the target, the exact optimum of max_spots spots is the answer (reached when it
// does).
PlanResult plan_smallest(const DetectionMatrix& optimisation, const DetectionMatrix& validation,
                         double target, int max_spots, SolverLimits limits);

}  // namespace cellguard::placement
