// Versioned JSON files with validation (DESIGN §2, §12).
//
// Every loader reports the first problem as an InputError naming the file,
// the JSON pointer and what is wrong; the command-line tool prints it as one
// line and exits with status 2.
#pragma once

#include <nlohmann/json.hpp>

#include "core/file_rules.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>

#include "core/instance.hpp"
#include "core/scene.hpp"

namespace duet {

inline constexpr const char* kInstancesFormat = "duet.instances/1";
inline constexpr const char* kResultsFormat = "duet.results/1";

class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string pointer, std::string message);
  const std::string& file() const { return file_; }
  const std::string& pointer() const { return pointer_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_, pointer_, message_;
};

/// A read position in a parsed document: typed accessors that throw
/// InputError with this position's JSON pointer.
class JsonCursor {
 public:
  JsonCursor(const nlohmann::json& value, std::string file, std::string pointer = "");

  const nlohmann::json& value() const { return *value_; }
  const std::string& pointer() const { return pointer_; }
  const std::string& file() const { return file_; }
  [[noreturn]] void fail(const std::string& message) const;

  bool has(const std::string& key) const;
  JsonCursor at(const std::string& key) const;  // requires an object with that key
  JsonCursor at(std::size_t index) const;
  std::size_t array_size() const;               // requires an array

  double number() const;  // finite
  double positive() const;
  double non_negative() const;
  std::int64_t integer(std::int64_t lo, std::int64_t hi) const;
  std::uint64_t unsigned_integer() const;
  bool boolean() const;
  std::string string() const;

 private:
  const nlohmann::json* value_;
  std::string file_;
  std::string pointer_;
};

/// The whole file as bytes; InputError (file, "is a folder, not a file") for a
/// folder, (file, "cannot open the file") if it cannot be read.
std::string read_text_file(const std::string& path);
/// Parses a whole file; a syntax error or a missing file is an InputError.
nlohmann::json read_json_file(const std::string& path, FileKind kind = FileKind::scene);

nlohmann::json workspace_to_json(const WorkspaceModel& workspace);
nlohmann::json scene_to_json(const Scene& scene);
/// Reads a scene and checks it with validate_scene.
Scene scene_from_json(const JsonCursor& c);
/// The physical limits of DESIGN §3 that hold whatever a scene's values:
/// - 0 < grasp_height < objects.height_min and < shelf.height (the hand grasps
///   every object below its top, under the ceiling); 0 < standby_height < shelf.height;
/// - objects fit the open hand: 2 x radius_max + 2 x panda::kGraspClearance <=
///   panda::kMaxOpening;
/// - every robot's standby lies at least panda::kStandbyLimitMargin inside
///   every Panda joint position limit;
/// - every robot has place slots, all outside the shelf's footprint (walls
///   included: |x| <= width/2 + wall and 0 <= y <= depth + wall is the shelf).
/// InputError(file, pointer + "/<key>", ...) at the first violation, where
/// `pointer` is where the scene sits in its file ("" or "/scene").
/// (Collision-free standbys need the collision world, planners/motion.)
void validate_scene(const Scene& scene, const std::string& file, const std::string& pointer = "");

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

/// Writes text to path atomically: a new temporary file beside it
/// (mkstemp on "<path>.tmp.XXXXXX", so never through a planted symlink), then
/// rename over path.  The temporary file is removed on every failure.
void write_file_atomic(const std::string& path, const std::string& text);

/// The JSON pointer of the first NaN or infinity in `j`, or "" (nlohmann writes them as null).
std::string non_finite_at(const nlohmann::json& j, const std::string& pointer = "");

/// Canonical serialization used for every file Duet writes; std::logic_error
/// when `j` holds a non-finite number (a bug: inputs are checked before).
std::string dump_pretty(const nlohmann::json& j);

}  // namespace duet
