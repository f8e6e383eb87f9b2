// duet agreement: the ORP–motion agreement of an instance set (DESIGN §14,
// planners/motion/reachability.hpp): of the picks the T-graph calls
// accessible before anything is relocated, how many have a collision-free grasp.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "core/json_io.hpp"
#include "experiments/cli/command.hpp"
#include "planners/motion/reachability.hpp"

namespace duet {

CommandAction declare_agreement(CLI::App& c) {
  struct Options {
    std::string instances, scene;
  };
  auto o = std::make_shared<Options>();
  c.add_option("--instances", o->instances, "instances file")->required();
  c.add_option("--scene", o->scene, "judge the picks in this scene (preset or JSON file) instead of the file's own, "
                                    "e.g. with another grasp grid (the same robots)");
  return [o] {
    const InstanceSet set = load_instances(o->instances);
    Scene scene = set.scene;
    if (!o->scene.empty()) {
      scene = load_scene(o->scene);
      if (scene.robot_count() != set.scene.robot_count())
        throw InputError(o->scene, "/robots", "has " + std::to_string(scene.robot_count()) + " robots, the instances' scene " +
                                                  std::to_string(set.scene.robot_count()));
    }
    const Agreement a = orp_motion_agreement(scene, set.instances);
    const nlohmann::json out{{"instances", set.instances.size()}, {"scene", scene.name}, {"accessible", a.accessible},
                             {"graspable", a.graspable}, {"fraction", a.fraction()}};
    std::printf("%s\n", out.dump().c_str());
    std::fprintf(stderr, "duet: %d of %d picks accessible in the T-graph before any relocation have a collision-free grasp (%.1f %%)\n",
                 a.graspable, a.accessible, 100.0 * a.fraction());
    return 0;
  };
}

}  // namespace duet
