#include "tools/placement/placement_setup.hpp"

#include "daemon/config/yaml_reader.hpp"

namespace cellguard::placement {

using config::YamlNode;

namespace {

RegionSurface read_surface(const YamlNode& node) {
  const std::string name = node.as_string();
  if (name == "side") return RegionSurface::kSide;
  if (name == "end_a") return RegionSurface::kEndA;
  if (name == "end_b") return RegionSurface::kEndB;
  node.fail("expected side, end_a or end_b");
}

NodeRegion read_region(const YamlNode& node) {
  node.expect_keys({"link", "surface", "spacing", "tilts", "stagger"});
  NodeRegion region;
  region.link = node["link"].as_string();
  if (node.has("surface")) region.surface = read_surface(node["surface"]);
  if (node.has("spacing")) region.spacing_m = node["spacing"].as_double_in(0.005, 1.0);
  if (node.has("stagger")) region.stagger = node["stagger"].as_bool();
  if (node.has("tilts")) {
    region.tilts_rad = node["tilts"].as_doubles(0);
    if (region.tilts_rad.empty()) node["tilts"].fail("needs at least one tilt");
    for (const double tilt : region.tilts_rad) {
      if (tilt < -1.5 || tilt > 1.5) node["tilts"].fail("tilts lie within [-1.5, 1.5] rad");
    }
  }
  return region;
}

PersonRegion read_person(const YamlNode& node) {
  node.expect_keys({"radius", "azimuth", "stature", "reach", "close_reach", "close_gap", "close_seen_within",
                    "close_links"});
  PersonRegion person;
  const auto read_range = [&](const char* key, double lo, double hi, double& min, double& max) {
    if (!node.has(key)) return;
    const std::vector<double> range = node[key].as_doubles(2);
    if (range[0] < lo || range[1] > hi || !(range[0] <= range[1])) {
      node[key].fail("expected [min, max] within [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    min = range[0];
    max = range[1];
  };
  read_range("radius", 0.0, 10.0, person.radius_min_m, person.radius_max_m);
  read_range("azimuth", -3.2, 3.2, person.azimuth_min_rad, person.azimuth_max_rad);
  read_range("stature", simcell::kMinStature, simcell::kMaxStature, person.stature_min_m,
             person.stature_max_m);
  if (node.has("reach")) person.reach = node["reach"].as_double_in(0.0, 1.0);
  if (node.has("close_reach")) person.close_reach = node["close_reach"].as_double_in(0.0, 1.0);
  read_range("close_gap", 0.0, 0.8, person.close_gap_min_m, person.close_gap_max_m);
  if (node.has("close_seen_within"))
    person.close_seen_within_m = node["close_seen_within"].as_double_in(0.01, 2.0);
  if (node.has("close_links")) {
    const YamlNode links = node["close_links"];
    for (std::size_t i = 0; i < links.size(); ++i) person.close_links.push_back(links.at(i).as_string());
    if (person.close_links.empty()) links.fail("needs at least one link (or leave the key out)");
  }
  return person;
}

}  // namespace

PlacementSetup load_placement_setup(const std::string& path) {
  const YamlNode root = YamlNode::load_file(path);
  root.expect_keys({"format", "standoff", "regions", "person"});
  if (root["format"].as_string() != "cellguard-placement/1")
    root["format"].fail("expected 'cellguard-placement/1'");
  PlacementSetup setup;
  if (root.has("standoff")) setup.standoff_m = root["standoff"].as_double_in(0.0, 0.05);
  const YamlNode regions = root["regions"];
  if (regions.size() == 0) regions.fail("needs at least one region");
  for (std::size_t i = 0; i < regions.size(); ++i) setup.regions.push_back(read_region(regions.at(i)));
  if (root.has("person")) setup.person = read_person(root["person"]);
  return setup;
}

}  // namespace cellguard::placement
