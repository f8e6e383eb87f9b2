// The portable seeded instance sampler (DESIGN §4).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "core/instance.hpp"
#include "core/scene.hpp"

namespace duet {

/// Thrown when the scene cannot hold the requested instance.
class SamplingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Seed of instance `index` of the set (seed, objects): independent of how
/// many instances are drawn.
std::uint64_t instance_stream_seed(std::uint64_t seed, int objects, int index);

/// Draws instance `index` of the set (seed, objects) in the scene: objects
/// uniformly in the shelf without overlap, the target among objects inside
/// every robot's workspace and the scene's target region; trivial and infeasible draws are redrawn from the
/// same stream.  Positions and sizes are on a 0.1 mm lattice.  `draws`, if
/// given, is increased by what this instance's draws became.
Instance draw_instance(const Scene& scene, int objects, std::uint64_t seed, int index, DrawCounts* draws = nullptr);

/// `count` instances, instance i = draw_instance(scene, objects, seed, i);
/// the set records the draws.
InstanceSet generate_instances(const Scene& scene, int objects, int count, std::uint64_t seed);

/// One line on what the draws became, e.g. "41 draws for 30 instances:
/// 24.4 % infeasible, 2.4 % trivial, 0.0 % without a target".
std::string describe_draws(const DrawCounts& draws);

/// Why an instance is unusable for the protocol ("" if usable): trivial
/// (a robot reaches the target directly) or infeasible (no robot has a plan).
std::string instance_defect(const Scene& scene, const Instance& instance);

}  // namespace duet
