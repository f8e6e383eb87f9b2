// Versioned JSON files with validation (DESIGN §2, §12), one concept per
// file: the cursor (json_cursor.hpp), reading and writing files
// (json_file.hpp), scenes (scene_json.hpp) and instances (instance_json.hpp).
// This header includes them all.
#pragma once

#include "core/instance_json.hpp"
#include "core/json_cursor.hpp"
#include "core/json_file.hpp"
#include "core/scene_json.hpp"

namespace duet {

inline constexpr const char* kResultsFormat = "duet.results/1";

}  // namespace duet
