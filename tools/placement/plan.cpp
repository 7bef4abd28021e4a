#include "tools/placement/plan.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>

#include "tools/placement/report.hpp"

namespace cellguard::placement {

PlanFigure make_figure(int spots, int detected, int samples) {
  PlanFigure f;
  f.spots = spots;
  f.samples = samples;
  f.detected = detected;
  f.fraction = samples > 0 ? static_cast<double>(detected) / samples : 0.0;
  f.lower95 = clopper_pearson(detected, samples)[0];
  return f;
}

std::vector<int> prefix_detected(const DetectionMatrix& matrix, const std::vector<int>& order, int limit) {
  std::vector<std::uint64_t> covered(static_cast<std::size_t>(matrix.words()), 0);
  std::vector<int> counts;
  int count = 0;
  const std::size_t n = std::min(order.size(), static_cast<std::size_t>(std::max(limit, 0)));
  for (std::size_t k = 0; k < n; ++k) {
    const auto row = matrix.row(order[k]);
    for (std::size_t w = 0; w < covered.size(); ++w) {
      count += std::popcount(row[w] & ~covered[w]);
      covered[w] |= row[w];
    }
    counts.push_back(count);
  }
  return counts;
}

PlanFigure figure_of(const DetectionMatrix& validation, const std::vector<int>& nodes) {
  return make_figure(static_cast<int>(nodes.size()), covered_samples(validation, nodes),
                     validation.samples());
}

PlanResult plan_smallest(const DetectionMatrix& optimisation, const DetectionMatrix& validation,
                         double target, int max_spots, SolverLimits limits) {
  PlanResult result;
  const int limit = std::min(max_spots, optimisation.nodes());
  const std::vector<int> order = greedy_order(optimisation);
  const std::vector<int> detected = prefix_detected(validation, order, limit);
  int first_reaching = 0;  // 0: none
  for (std::size_t k = 0; k < detected.size(); ++k) {
    const PlanFigure f = make_figure(static_cast<int>(k + 1), detected[k], validation.samples());
    result.greedy.push_back(f);
    if (first_reaching == 0 && f.lower95 >= target) first_reaching = f.spots;
  }

  const auto exact = [&](int spots) {
    return ilp_coverage(optimisation, spots, greedy_coverage(optimisation, spots), limits);
  };
  int below = 0;  // the exact search goes down from here
  if (first_reaching > 0) {
    result.selection.nodes.assign(order.begin(), order.begin() + first_reaching);
    std::sort(result.selection.nodes.begin(), result.selection.nodes.end());
    result.selection.objective = covered_samples(optimisation, result.selection.nodes);
    below = first_reaching - 1;
  } else {
    result.selection = exact(limit);
    below = figure_of(validation, result.selection.nodes).lower95 >= target ? limit - 1 : 0;
  }
  for (int k = below; k >= 1; --k) {
    const Selection tried = exact(k);
    const PlanFigure f = figure_of(validation, tried.nodes);
    result.refined.push_back(f);
    if (f.lower95 < target) break;
    result.selection = tried;
  }
  result.validation = figure_of(validation, result.selection.nodes);
  result.reached = result.validation.lower95 >= target;
  return result;
}

}  // namespace cellguard::placement
