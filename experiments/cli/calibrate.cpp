// duet calibrate: a scene's standby configurations and reach grid, by IK.
#include <cstdio>
#include <memory>

#include "core/json_io.hpp"
#include "experiments/cli/command.hpp"
#include "planners/motion/reachability.hpp"

namespace duet {

CommandAction declare_calibrate(CLI::App& c) {
  struct Options {
    std::string scene = "paper", out;
    double spacing = 0.05;
  };
  auto o = std::make_shared<Options>();
  c.add_option("--scene", o->scene, "scene preset or JSON file")->capture_default_str();
  c.add_option("--spacing", o->spacing, "reach grid spacing (m)")->check(CLI::Range(0.01, 0.5))->capture_default_str();
  c.add_option("--out", o->out, "scene JSON file to write")->required();
  return [o] {
    const Scene scene = calibrate_scene(load_scene(o->scene), o->spacing);
    write_file_atomic(o->out, dump_pretty(scene_to_json(scene)));
    std::fprintf(stderr, "duet: wrote the calibrated scene to %s\n", o->out.c_str());
    return 0;
  };
}

}  // namespace duet
