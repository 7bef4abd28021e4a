#pragma once
// The view's three channels as JSON (docs/view.md): /cell/scene (foxglove.SceneUpdate), /cell/state and
// /cell/spots, with their JSON schemas. The geometry comes from the cell model at the frame's joints.
#include <memory>
#include <string>

#include "control/cell_model.hpp"
#include "daemon/view/view_frame.hpp"

namespace cellguard::view {

// The colours of the scene and the page, "#rrggbb".
const char* level_colour(const std::string& level) noexcept;  // low, medium, high, stop, waiting
const char* fate_colour(const std::string& fate) noexcept;    // person, cell, self, none, fault
inline constexpr const char* kPeopleColour = "#f0c8a0";       // the simulator's people (truth)

class SceneBuilder {
 public:
  explicit SceneBuilder(const control::CellModel& cell);
  ~SceneBuilder();
  SceneBuilder(const SceneBuilder&) = delete;
  SceneBuilder& operator=(const SceneBuilder&) = delete;

  [[nodiscard]] std::string scene_json(const ViewFrame& frame) const;
  [[nodiscard]] std::string state_json(const ViewFrame& frame) const;
  [[nodiscard]] std::string spots_json(const ViewFrame& frame) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The JSON schemas of the channels (schemaEncoding "jsonschema").
std::string scene_schema();
std::string state_schema();
std::string spots_schema();

}  // namespace cellguard::view
