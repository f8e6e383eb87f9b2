// Versions of the libraries core is built with, for results headers.
#pragma once

#include <nlohmann/json.hpp>

namespace duet {

/// {"eigen": "3.4.0", "cgal": "5.5.1", "nlohmann_json": "3.11.2"}
nlohmann::json core_library_versions();

}  // namespace duet
