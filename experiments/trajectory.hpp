// Trajectory files (format duet.trajectory/2, docs/formats.md): one run's
// timed joint motion, self-describing, with the scene and the instance's
// objects, for replay (analysis/replay.py) and viewing.
#pragma once

#include <nlohmann/json.hpp>

#include "core/instance.hpp"
#include "core/scene.hpp"
#include "planners/pipeline/run_record.hpp"

namespace duet {

nlohmann::json trajectory_to_json(const RunRecord& record, const Scene& scene, const Instance& instance);

}  // namespace duet
