#pragma once
// The simulated cell's people as the view draws them: the simulator's truth at a simulated time, apart from
// what the spots saw (docs/view.md). Pure: the scenario's tracks are evaluated, the simulator's own state is
// not read, so any thread may ask.
#include <vector>

#include "daemon/view/view_frame.hpp"
#include "drivers/simcell/person_track.hpp"

namespace cellguard::view {

class SimulatedPeople {
 public:
  explicit SimulatedPeople(const simcell::Scenario& scenario);
  [[nodiscard]] std::vector<ViewBody> at(double time_s) const;

 private:
  std::vector<simcell::PersonTrack> tracks_;
};

}  // namespace cellguard::view
