// duet calibrate: a scene's standby configurations and reach grid, by IK,
// optionally for a new layout of its robots (planners/motion/layout.hpp).
#include <cstdio>
#include <memory>

#include "core/json_io.hpp"
#include "core/file_rules.hpp"
#include "experiments/cli/command.hpp"
#include "planners/motion/layout.hpp"
#include "planners/motion/reachability.hpp"

namespace duet {

CommandAction declare_calibrate(CLI::App& c) {
  struct Options {
    std::string scene = "paper", out;
    double spacing = 0.05;
    double node_separation = 0.0, base_separation = 0.0, base_height = 0.0, base_depth = 0.0;
  };
  auto o = std::make_shared<Options>();
  c.add_option("--scene", o->scene, "scene preset or JSON file")->capture_default_str();
  c.add_option("--spacing", o->spacing, "reach grid spacing (m)")->check(CLI::Range(0.01, 0.5))->capture_default_str();
  auto* node = c.add_option("--node-separation", o->node_separation,
                             "move the two robot nodes to x = ±S/2 (m) before calibrating")->check(CLI::PositiveNumber);
  auto* base = c.add_option("--base-separation", o->base_separation,
                             "move the two bases (and their place slots) to x = ±B/2 (m)")->check(CLI::PositiveNumber);
  auto* height = c.add_option("--base-height", o->base_height,
                               "move the bases' mounting plane to H m above the shelf floor (negative: below)");
  auto* depth = c.add_option("--base-depth", o->base_depth, "move the bases (and their place slots) to D m in front of the shelf");
  c.add_option("--out", o->out, "scene JSON file to write")->required();
  return [o, node, base, height, depth] {
    check_output("--out", o->out, OutputKind::file, {o->scene});
    const Scene loaded = load_scene(o->scene);
    Scene scene;
    if (node->count() > 0 || base->count() > 0 || height->count() > 0 || depth->count() > 0) {
      Layout layout = layout_of(loaded);
      if (node->count() > 0) layout.node_separation = o->node_separation;
      if (base->count() > 0) layout.base_separation = o->base_separation;
      if (height->count() > 0) layout.base_height = o->base_height;
      if (depth->count() > 0) layout.base_depth = o->base_depth;
      scene = apply_layout(loaded, layout, o->scene, o->spacing);
    } else {
      scene = calibrate_scene(loaded, o->spacing);
    }
    write_file_atomic(o->out, dump_pretty(scene_to_json(scene)));
    std::fprintf(stderr, "duet: wrote the calibrated scene to %s\n", o->out.c_str());
    return 0;
  };
}

}  // namespace duet
