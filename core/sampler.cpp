#include "core/sampler.hpp"

#include <cmath>
#include <cstdio>

#include "core/random.hpp"
#include "core/tgraph.hpp"

namespace duet {
namespace {

constexpr double kLattice = 1e-4;  // 0.1 mm: readable files, still uniform in practice
constexpr int kAttempts = 1000;    // redraws of one instance before giving up
constexpr int kTriesPerObject = 2000;

// A uniform lattice value in [lo, hi]; k / 10000.0 is correctly rounded.
double lattice_uniform(RandomStream& rng, double lo, double hi) {
  const auto klo = static_cast<std::int64_t>(std::ceil(lo / kLattice));
  const auto khi = static_cast<std::int64_t>(std::floor(hi / kLattice));
  if (khi < klo) return std::nan("");
  return static_cast<double>(rng.uniform_int(klo, khi)) / 10000.0;
}

bool place_objects(const Scene& scene, int count, RandomStream& rng, std::vector<Object>& out) {
  const ObjectRanges& ranges = scene.objects;
  const double half = scene.shelf.width / 2.0;
  out.clear();
  for (int id = 0; id < count; ++id) {
    bool placed = false;
    for (int attempt = 0; attempt < kTriesPerObject && !placed; ++attempt) {
      Object o;
      o.id = id;
      o.r = lattice_uniform(rng, ranges.radius_min, ranges.radius_max);
      o.h = lattice_uniform(rng, ranges.height_min, ranges.height_max);
      o.x = lattice_uniform(rng, -half + o.r, half - o.r);
      o.y = lattice_uniform(rng, o.r, scene.shelf.depth - o.r);
      if (!std::isfinite(o.r + o.h + o.x + o.y)) return false;
      if (!inside_shelf(scene.shelf, o.centre(), o.r)) continue;
      bool clear = true;
      for (const Object& p : out) {
        const double gap = o.r + p.r + ranges.gap;
        if (squared_distance(o.centre(), p.centre()) < gap * gap) {
          clear = false;
          break;
        }
      }
      if (clear) {
        out.push_back(o);
        placed = true;
      }
    }
    if (!placed) return false;
  }
  return true;
}

}  // namespace

std::uint64_t instance_stream_seed(std::uint64_t seed, int objects, int index) {
  return derive_seed(derive_seed(seed, static_cast<std::uint64_t>(objects)),
                     static_cast<std::uint64_t>(index));
}

std::string instance_defect(const Scene& scene, const Instance& instance) {
  const Clutter clutter(instance, scene);
  bool any_plan = false;
  for (int robot = 1; robot <= scene.robot_count(); ++robot) {
    const auto plan = plan_for_robot(clutter, robot, ObjectSet{}, ObjectSet{});
    if (!plan) continue;
    any_plan = true;
    if (plan->objects.size() == 1) return "trivial";
  }
  return any_plan ? "" : "infeasible";
}

std::string describe_draws(const DrawCounts& d) {
  char text[200];
  std::snprintf(text, sizeof text, "%lld draws for %lld instances: %.1f %% infeasible, %.1f %% trivial, %.1f %% without a target",
                static_cast<long long>(d.total), static_cast<long long>(d.accepted), 100.0 * d.fraction(d.infeasible),
                100.0 * d.fraction(d.trivial), 100.0 * d.fraction(d.no_target));
  std::string line = text;
  if (d.unplaced > 0) line += ", " + std::to_string(d.unplaced) + " overfull";
  return line;
}

Instance draw_instance(const Scene& scene, int objects, std::uint64_t seed, int index, DrawCounts* draws) {
  Instance inst;
  inst.seed = instance_stream_seed(seed, objects, index);
  char id[96];
  std::snprintf(id, sizeof id, "n%d-s%llu-%04d", objects, static_cast<unsigned long long>(seed),
                index);
  inst.id = id;
  DrawCounts local;
  DrawCounts& count = draws != nullptr ? *draws : local;
  RandomStream rng(inst.seed);
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    ++count.total;
    if (!place_objects(scene, objects, rng, inst.objects)) {
      ++count.unplaced;
      continue;
    }
    std::vector<int> candidates;
    for (const Object& o : inst.objects) {
      bool everywhere = scene.target_region.contains(o.centre());
      for (const RobotSetup& r : scene.robots)
        everywhere = everywhere && in_workspace(scene, r.id, o.centre());
      if (everywhere) candidates.push_back(o.id);
    }
    if (candidates.empty()) {
      ++count.no_target;
      continue;
    }
    inst.target = candidates[rng.uniform_index(candidates.size())];
    const std::string defect = instance_defect(scene, inst);
    if (defect.empty()) {
      ++count.accepted;
      return inst;
    }
    ++(defect == "trivial" ? count.trivial : count.infeasible);
  }
  throw SamplingError("could not draw instance " + std::to_string(index) + " with " +
                      std::to_string(objects) + " objects in " + std::to_string(kAttempts) +
                      " attempts: the shelf is too full or the target region is empty");
}

InstanceSet generate_instances(const Scene& scene, int objects, int count, std::uint64_t seed) {
  InstanceSet set;
  set.scene = scene;
  set.generator = GeneratorInfo{seed, objects, count, DrawCounts{}};
  for (int i = 0; i < count; ++i) set.instances.push_back(draw_instance(scene, objects, seed, i, &*set.generator.draws));
  return set;
}

}  // namespace duet
