// Instances: N upright cylinders in the shelf and a target (DESIGN §4).
#pragma once

#include <cstdint>
#include <string>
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

/// How an instance set was drawn (absent for hand-made sets).
struct GeneratorInfo {
  std::uint64_t seed = 0;
  int objects = 0;
  int count = 0;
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
