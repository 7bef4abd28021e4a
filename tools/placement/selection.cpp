#include "tools/placement/selection.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <ctime>
#include <numeric>
#include <queue>

namespace cellguard::placement {

namespace {

double process_cpu_s() {
  timespec now{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

int gain(std::span<const std::uint64_t> row, const std::vector<std::uint64_t>& covered) {
  int count = 0;
  for (std::size_t w = 0; w < row.size(); ++w) count += std::popcount(row[w] & ~covered[w]);
  return count;
}

void add_row(std::span<const std::uint64_t> row, std::vector<std::uint64_t>& covered) {
  for (std::size_t w = 0; w < row.size(); ++w) covered[w] |= row[w];
}

std::vector<double> detected_field_sums(const DetectionMatrix& matrix) {
  std::vector<double> sums(static_cast<std::size_t>(matrix.nodes()), 0.0);
  for (int n = 0; n < matrix.nodes(); ++n) {
    for (int s = 0; s < matrix.samples(); ++s) sums[static_cast<std::size_t>(n)] += matrix.hit_field(n, s);
  }
  return sums;
}

struct LazyEntry {
  int upper_gain;  // a marginal gain computed earlier: by submodularity at least the current one
  int node;
  bool operator<(const LazyEntry& other) const {
    return upper_gain != other.upper_gain ? upper_gain < other.upper_gain : node > other.node;
  }
};

// Greedy up to `spots` nodes; with bound != nullptr also the data-dependent bound.
std::vector<int> lazy_greedy(const DetectionMatrix& matrix, int spots, double* bound) {
  std::vector<std::uint64_t> covered(static_cast<std::size_t>(matrix.words()), 0);
  std::priority_queue<LazyEntry> queue;
  for (int n = 0; n < matrix.nodes(); ++n) queue.push({gain(matrix.row(n), covered), n});
  std::vector<int> chosen;
  int value = 0;
  // f(S_j) + the `spots` largest upper gains: the heap's values are upper bounds of the true gains, so
  // the sum over its top is a valid (if looser) bound; the exact one is taken for the final set.
  const auto bound_from_heap = [&] {
    std::priority_queue<LazyEntry> copy = queue;
    double total = value;
    for (int k = 0; k < spots && !copy.empty(); ++k) {
      total += copy.top().upper_gain;
      copy.pop();
    }
    return total;
  };
  if (bound != nullptr) *bound = bound_from_heap();
  while (static_cast<int>(chosen.size()) < spots && !queue.empty()) {
    LazyEntry top = queue.top();
    queue.pop();
    const int current = gain(matrix.row(top.node), covered);
    if (!queue.empty() && current < queue.top().upper_gain) {
      queue.push({current, top.node});
      continue;
    }
    chosen.push_back(top.node);
    value += current;
    add_row(matrix.row(top.node), covered);
    if (bound != nullptr) *bound = std::min(*bound, bound_from_heap());
  }
  if (bound != nullptr) {
    std::vector<int> gains;
    for (int n = 0; n < matrix.nodes(); ++n) gains.push_back(gain(matrix.row(n), covered));
    std::sort(gains.begin(), gains.end(), std::greater<>());
    double exact = value;
    for (int k = 0; k < spots && k < static_cast<int>(gains.size()); ++k)
      exact += gains[static_cast<std::size_t>(k)];
    *bound = std::min(*bound, exact);
  }
  return chosen;
}

}  // namespace

int covered_samples(const DetectionMatrix& matrix, std::span<const int> nodes) {
  std::vector<std::uint64_t> covered(static_cast<std::size_t>(matrix.words()), 0);
  for (const int n : nodes) add_row(matrix.row(n), covered);
  int count = 0;
  for (const std::uint64_t word : covered) count += std::popcount(word);
  return count;
}

double paper_cost(const DetectionMatrix& matrix, std::span<const int> nodes) {
  double max_sum = 0.0;
  for (int s = 0; s < matrix.samples(); ++s) max_sum += matrix.max_field(s);
  double cost = max_sum * matrix.nodes();
  for (const int n : nodes) {
    for (int s = 0; s < matrix.samples(); ++s) cost -= matrix.hit_field(n, s);
  }
  return cost;
}

std::vector<int> paper_order(const DetectionMatrix& matrix) {
  const std::vector<double> sums = detected_field_sums(matrix);
  std::vector<int> order(static_cast<std::size_t>(matrix.nodes()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return sums[static_cast<std::size_t>(a)] > sums[static_cast<std::size_t>(b)];
  });
  return order;
}

SolveTimer::SolveTimer() : wall_began_(std::chrono::steady_clock::now()), cpu_began_s_(process_cpu_s()) {}

void SolveTimer::stop(Selection& selection) const {
  selection.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_began_).count();
  selection.cpu_time_s = process_cpu_s() - cpu_began_s_;
}

Selection top_n_paper(const DetectionMatrix& matrix, int spots) {
  const SolveTimer timer;
  std::vector<int> order = paper_order(matrix);
  order.resize(static_cast<std::size_t>(std::clamp(spots, 0, matrix.nodes())));
  std::sort(order.begin(), order.end());
  Selection selection;
  selection.nodes = order;
  selection.objective = paper_cost(matrix, selection.nodes);
  selection.bound = selection.objective;
  selection.proven_optimal = true;
  timer.stop(selection);
  return selection;
}

Selection greedy_coverage(const DetectionMatrix& matrix, int spots) {
  const SolveTimer timer;
  Selection selection;
  selection.nodes = lazy_greedy(matrix, spots, &selection.bound);
  std::sort(selection.nodes.begin(), selection.nodes.end());
  selection.objective = covered_samples(matrix, selection.nodes);
  selection.gap = (selection.bound - selection.objective) / std::max(selection.objective, 1e-9);
  selection.proven_optimal = selection.bound <= selection.objective;
  timer.stop(selection);
  return selection;
}

std::vector<int> greedy_order(const DetectionMatrix& matrix) {
  std::vector<int> order = lazy_greedy(matrix, matrix.nodes(), nullptr);
  std::vector<bool> taken(static_cast<std::size_t>(matrix.nodes()), false);
  for (const int n : order) taken[static_cast<std::size_t>(n)] = true;
  for (int n = 0; n < matrix.nodes(); ++n) {
    if (!taken[static_cast<std::size_t>(n)]) order.push_back(n);
  }
  return order;
}

}  // namespace cellguard::placement
