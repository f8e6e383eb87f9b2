// Versions of the libraries the planners are built with (OMPL, FCL, Ceres),
// for results headers (DESIGN §2), next to core_library_versions().
#pragma once

#include <nlohmann/json.hpp>

namespace duet {

/// {"ompl": "1.5.2", "fcl": "0.7.0", "ceres": "2.1.0"}, from the libraries' headers.
nlohmann::json planner_library_versions();

}  // namespace duet
