// Instances and instance sets as JSON (DESIGN §4, docs/formats.md), each
// checked against its scene; load_scene takes a preset name or a file.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "core/instance.hpp"
#include "core/json_cursor.hpp"
#include "core/scene.hpp"

namespace duet {

inline constexpr const char* kInstancesFormat = "duet.instances/1";

nlohmann::json instance_to_json(const Instance& instance);
/// Validates an instance against the scene: a safe id (is_safe_file_name),
/// radii that fit the open hand, objects inside the shelf, not overlapping and
/// clear of every robot node (centre farther than r + tgraph.margin), the target id.
Instance instance_from_json(const JsonCursor& c, const Scene& scene);

nlohmann::json instances_to_json(const InstanceSet& set);
InstanceSet instances_from_json(const JsonCursor& c);
InstanceSet load_instances(const std::string& path);

/// A scene by preset name, or from a JSON file (a scene object, or an
/// instances file whose scene is taken).  Unknown names are InputErrors.
Scene load_scene(const std::string& name_or_path);

}  // namespace duet
