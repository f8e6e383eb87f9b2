// One run with motion (DESIGN §6-§8): the allocator's tasks are sequenced
// into MMAS steps, and every step is planned as a joint motion of the robots
// that act in it (IK for its goals, RRTConnect from the current
// configurations) and executed in the collision world.  SEARCH hands over all
// its tasks at once, so all its steps are planned before the next decision;
// the online methods one task at a time (paper §IV-C).  A pick that cannot be
// planned marks (robot, object), counts a replan and re-enters the allocator;
// a place that cannot be planned tries the robot's next slot.
#pragma once

#include "core/instance.hpp"
#include "core/scene.hpp"
#include "planners/pipeline/pipeline.hpp"

namespace duet {

RunRecord run_with_motion(const Scene& scene, const Instance& instance, const std::string& method,
                          const RunOptions& options);

}  // namespace duet
