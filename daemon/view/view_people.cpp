#include "daemon/view/view_people.hpp"

namespace cellguard::view {

SimulatedPeople::SimulatedPeople(const simcell::Scenario& scenario) {
  for (const simcell::PersonSpec& person : scenario.people) tracks_.emplace_back(person);
}

std::vector<ViewBody> SimulatedPeople::at(double time_s) const {
  std::vector<ViewBody> bodies;
  simcell::PersonCapsules capsules;
  for (const simcell::PersonTrack& track : tracks_) {
    track.capsules(track.pose(time_s), capsules);
    for (const simcell::CapsuleShape& c : capsules) {
      bodies.push_back({{c.a.x(), c.a.y(), c.a.z()}, {c.b.x(), c.b.y(), c.b.z()}, c.radius});
    }
  }
  return bodies;
}

}  // namespace cellguard::view
