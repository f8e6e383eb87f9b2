// duet generate: a seeded instance set (DESIGN §4), identical on every machine.
#include <cstdio>
#include <memory>

#include "core/json_io.hpp"
#include "core/object_set.hpp"
#include "core/sampler.hpp"
#include "experiments/cli/command.hpp"
#include "planners/motion/reachability.hpp"

namespace duet {

CommandAction declare_generate(CLI::App& c) {
  struct Options {
    std::string scene = "paper", seed, out;
    int objects = 0, count = 0;
  };
  auto o = std::make_shared<Options>();
  c.add_option("--scene", o->scene, "scene preset or JSON file")->capture_default_str();
  c.add_option("--objects", o->objects, "objects per instance (N)")->required()->check(CLI::Range(2, kMaxObjects));
  c.add_option("--count", o->count, "number of instances")->required()->check(CLI::Range(1, 1000000));
  c.add_option("--seed", o->seed, "seed of the set (0 to 2^64-1)")->required();
  c.add_option("--out", o->out, "instances file to write")->required();
  return [o] {
    check_output("--out", o->out, OutputKind::file, {o->scene});
    check_instance_set_size(o->count, o->objects, "--count", "");
    const std::uint64_t seed = parse_seed(o->seed);
    const Scene scene = load_scene(o->scene);
    check_standby_clear(scene, o->scene);
    // About 20 us per object and instance drawn (T-graph plans included, 2-core machine): say so
    // before a long draw, which prints nothing until it is written.
    const double estimate_s = 2e-5 * o->objects * o->count;
    if (estimate_s > 5.0)
      std::fprintf(stderr, "duet generate: drawing %d instances of %d objects, about %.0f s\n", o->count, o->objects, estimate_s);
    const InstanceSet set = generate_instances(scene, o->objects, o->count, seed);
    write_file_atomic(o->out, dump_pretty(instances_to_json(set)));
    std::fprintf(stderr, "duet: wrote %d instances of %d objects to %s (%s)\n", o->count, o->objects, o->out.c_str(),
                 describe_draws(*set.generator.draws).c_str());
    return 0;
  };
}

}  // namespace duet
