#include "drivers/simcell/scenario.hpp"

#include <stdexcept>

namespace cellguard::simcell {

void add_fixtures(Scenario& scenario, const std::vector<control::ConvexPolytope>& obstacles) {
  if (scenario.objects.size() + obstacles.size() > kMaxObjects) {
    throw std::invalid_argument("more than " + std::to_string(kMaxObjects) +
                                " objects with the cell's fixtures");
  }
  for (const control::ConvexPolytope& obstacle : obstacles) {
    scenario.objects.push_back({obstacle.name, hull_from_polytope(obstacle)});
  }
}

}  // namespace cellguard::simcell
