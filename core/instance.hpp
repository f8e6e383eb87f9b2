// Instances: N upright cylinders in the shelf and a target (DESIGN §4).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry.hpp"
#include "core/scene.hpp"

namespace duet {

struct Object {
  int id = 0;
  double x = 0.0;
  double y = 0.0;
  double r = 0.0;  // radius
  double h = 0.0;  // height
  Vec2 centre() const { return Vec2{x, y}; }
  friend bool operator==(const Object&, const Object&) = default;
};

struct Instance {
  std::string id;
  std::uint64_t seed = 0;  // the instance's own stream (DESIGN §4)
  int target = 0;
  std::vector<Object> objects;  // objects[i].id == i
  int object_count() const { return static_cast<int>(objects.size()); }
  friend bool operator==(const Instance&, const Instance&) = default;
};

/// Instance ids (and method names) become file names: `duet run
/// --trajectories DIR` writes DIR/<id>__<method>.json.  So a safe name is 1 to
/// kMaxNameLength characters from [A-Za-z0-9._-], the first a letter or a digit:
/// no slash, no "." or "..", no leading dash.  The sampler's ids
/// (n<N>-s<seed>-<index>) are such names.
inline constexpr std::size_t kMaxNameLength = 128;
inline constexpr const char* kSafeNameRule =
    "1 to 128 characters from [A-Za-z0-9._-], the first a letter or a digit";
constexpr bool is_safe_file_name(std::string_view name) {
  const auto alnum = [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9');
  };
  if (name.empty() || name.size() > kMaxNameLength || !alnum(name.front())) return false;
  for (char ch : name)
    if (!alnum(ch) && ch != '.' && ch != '_' && ch != '-') return false;
  return true;
}

/// What the sampler's draws became (DESIGN §4).  Redraws select instances:
/// many infeasible draws bias a set toward sparse shelves, so every generated
/// set records them.  total = accepted + infeasible + trivial + no_target +
/// unplaced.
struct DrawCounts {
  std::int64_t total = 0;
  std::int64_t accepted = 0;
  std::int64_t infeasible = 0;  // no robot has a plan
  std::int64_t trivial = 0;     // a robot reaches the target directly
  std::int64_t no_target = 0;   // no object inside every workspace and the target region
  std::int64_t unplaced = 0;    // the objects did not fit without overlap
  double fraction(std::int64_t part) const { return total > 0 ? static_cast<double>(part) / static_cast<double>(total) : 0.0; }
  friend bool operator==(const DrawCounts&, const DrawCounts&) = default;
};

/// How an instance set was drawn (absent for hand-made sets).
struct GeneratorInfo {
  std::uint64_t seed = 0;
  int objects = 0;
  int count = 0;
  std::optional<DrawCounts> draws;  // absent in files of the first version
  friend bool operator==(const GeneratorInfo&, const GeneratorInfo&) = default;
};

/// The contents of an instances file: the scene, how it was drawn, the instances.
struct InstanceSet {
  Scene scene;
  GeneratorInfo generator;
  std::vector<Instance> instances;
  friend bool operator==(const InstanceSet&, const InstanceSet&) = default;
};

}  // namespace duet
