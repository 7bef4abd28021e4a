#include "daemon/config/convex_hull.hpp"

#include <cstdio>
#include <cstdlib>

#include "daemon/config/yaml_reader.hpp"

extern "C" {
#include <libqhull_r/libqhull_r.h>
}

namespace cellguard::config {

control::ConvexPolytope convex_hull(const std::string& name, const std::vector<control::Vector3>& vertices,
                                    const std::string& where) {
  if (vertices.size() < 4) {
    throw ConfigError(where + ": a convex hull needs at least 4 vertices, got " +
                      std::to_string(vertices.size()));
  }
  std::vector<coordT> coordinates;
  coordinates.reserve(vertices.size() * 3);
  for (const auto& v : vertices) coordinates.insert(coordinates.end(), {v.x(), v.y(), v.z()});

  // qhull reports errors on a FILE*; keep its text for our message instead of printing it.
  char* error_text = nullptr;
  std::size_t error_size = 0;
  FILE* error_stream = open_memstream(&error_text, &error_size);

  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, error_stream);
  char flags[] = "qhull";  // merged facets: one half-space per face
  const int exit_code = qh_new_qhull(qh, 3, static_cast<int>(vertices.size()), coordinates.data(), False,
                                     flags, nullptr, error_stream);
  control::ConvexPolytope polytope;
  polytope.name = name;
  if (exit_code == 0) {
    facetT* facet = nullptr;
    FORALLfacets {
      polytope.planes.emplace_back(facet->normal[0], facet->normal[1], facet->normal[2], facet->offset);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int current_long = 0;
  int total_long = 0;
  qh_memfreeshort(qh, &current_long, &total_long);
  std::fclose(error_stream);
  std::string message = error_text ? std::string(error_text, error_size) : std::string();
  std::free(error_text);

  if (exit_code != 0) {
    const auto end = message.find('\n', message.find_first_not_of('\n'));
    throw ConfigError(where + ": the vertices do not span a volume (qhull: " +
                      message.substr(0, std::min<std::size_t>(end, 200)) + ")");
  }
  return polytope;
}

}  // namespace cellguard::config
