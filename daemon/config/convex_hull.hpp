#pragma once

#include <string>
#include <vector>

#include "control/point_filters.hpp"

namespace cellguard::config {

// Convex hull of a vertex list (qhull) as half-spaces. Throws ConfigError (with `where` as prefix) when
// the vertices do not span a volume.
control::ConvexPolytope convex_hull(const std::string& name, const std::vector<control::Vector3>& vertices,
                                    const std::string& where);

}  // namespace cellguard::config
