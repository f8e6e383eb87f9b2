// Multi-manipulator task allocation, MMTA (paper §IV-B, DESIGN §6).
//
// An allocator decides which robot relocates which object.  It sees the
// state as a plain value and returns the next tasks; the pipeline executes
// them and calls it again (online methods: one task per call) or after a
// motion failure (every method).  One file per method in this folder, plus
// one line in registry.cpp.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/object_set.hpp"
#include "core/instance.hpp"
#include "core/robots.hpp"
#include "core/scene.hpp"
#include "core/task.hpp"
#include "core/tgraph.hpp"
#include "planners/outcome.hpp"

namespace duet {

/// What an allocator decides from.
struct AllocationState {
  const Clutter* clutter = nullptr;  // the instance as the T-graph sees it
  const Scene* scene = nullptr;      // the geometry and timing behind it (methods that estimate durations)
  const Instance* instance = nullptr;
  std::vector<Task> executed;        // the tasks executed so far, in order
  ObjectSet removed;                 // S: objects already relocated
  PerRobot<ObjectSet> failed;        // F_i at failed[i]: motion failures of robot i
  int last_robot = 0;                // ℓ, the robot of the last executed task; 0 before any
  int tasks_done = 0;                // executed tasks so far
  bool replanning = false;           // a motion failure happened since the last decision

  int robot_count() const { return failed.size(); }
  const ObjectSet& failed_of(RobotId robot) const { return failed[robot]; }
};

struct Decision {
  std::vector<Task> tasks;       // the next tasks in order; empty: the run fails
  RunFailure failure;            // why tasks is empty; none means Failure::no_plan
  int plan_recomputations = 0;   // plan-in-use recomputations forced by access (not replans)
};

class Allocator {
 public:
  virtual ~Allocator() = default;
  virtual Decision decide(const AllocationState& state) = 0;
};

}  // namespace duet
