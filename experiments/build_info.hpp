// What a results header records about the program that wrote it (DESIGN §2).
#pragma once

#include <nlohmann/json.hpp>

namespace duet {

/// {"commit", "compiler", "libraries": {...}}: identical for the same build.
nlohmann::json build_info();
/// {"host", "date"}: differ between runs; excluded from byte comparisons.
nlohmann::json host_info();

}  // namespace duet
