// duet run: methods on an instance set into a results file (experiments/sweep.hpp).
#include <cstdio>
#include <memory>

#include "experiments/cli/command.hpp"
#include "experiments/sweep.hpp"
#include "planners/allocation/registry.hpp"
#include "planners/motion/planner_registry.hpp"

namespace duet {

CommandAction declare_run(CLI::App& c) {
  struct Options {
    SweepOptions sweep;
    std::string methods = "search,greedy,distance,random", time_limit, shard, planner;
    std::vector<std::string> parameters;
    bool no_progress = false;
    CLI::Option* shard_option = nullptr;
    CLI::Option* motion_option = nullptr;
    CLI::Option* planner_option = nullptr;
  };
  auto o = std::make_shared<Options>();
  o->sweep.motion = "rrtconnect";
  o->time_limit = default_text(o->sweep.run.time_limit_s);
  c.add_option("--instances", o->sweep.instances_path, "instances file")->required();
  c.add_option("--methods", o->methods, "comma-separated methods (" + allocator_names() + ")")->capture_default_str();
  o->motion_option = c.add_option("--motion", o->sweep.motion, "none (task level) or a motion planner: " + planner_names())
      ->capture_default_str();
  o->planner_option =
      c.add_option("--planner", o->planner, "the motion planner (" + planner_names() + "); the same as --motion NAME");
  c.add_option("--param", o->parameters,
               "NAME.KEY=VALUE: a declared parameter of a method or of the motion planner (repeatable; see duet params)");
  c.add_option("--workers", o->sweep.workers, "parallel runs")->check(CLI::Range(1, 256))->capture_default_str();
  c.add_flag("--resume", o->sweep.resume, "continue an interrupted results file");
  c.add_option("--time-limit", o->time_limit, "seconds per run (finite, positive)")->capture_default_str();
  c.add_option("--max-replans", o->sweep.run.max_replans, "replans before a run fails")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  c.add_flag("--no-progress", o->no_progress, "no progress display");
  c.add_option("--trajectories", o->sweep.trajectories, "folder for one trajectory file per run");
  c.add_option("--out", o->sweep.out, "results file (JSONL)")->required();
  o->shard_option = c.add_option("--shard", o->shard, "run only slice i of n (0 <= i < n; join the files with duet merge)");
  return [o] {
    SweepOptions& sweep = o->sweep;
    sweep.methods = parse_methods(o->methods);
    if (o->planner_option->count() > 0) {
      if (!find_planner(o->planner))
        throw InputError("--planner", "", "unknown motion planner \"" + o->planner + "\" (known: " + planner_names() +
                                              "; for task level give --motion none)");
      if (o->motion_option->count() > 0 && o->sweep.motion != o->planner)
        throw InputError("--planner", "", "\"" + o->planner + "\" contradicts --motion " + o->sweep.motion);
      sweep.motion = o->planner;
    }
    set_parameters(sweep, o->parameters);
    sweep.progress = !o->no_progress;
    sweep.run.time_limit_s = parse_time_limit(o->time_limit);
    // Given means checked: --shard "" is an error, not "no shard".
    if (o->shard_option->count() > 0) sweep.shard = parse_shard(o->shard);
    const SweepSummary s = run_sweep(sweep);
    std::fprintf(stderr, "duet: %d runs in %s (%d resumed, %d run now, %d unsuccessful) in %.2f s\n", s.total,
                 sweep.out.c_str(), s.resumed, s.ran, s.failures, s.wall_s);
    return s.errors > 0 ? 1 : 0;
  };
}

}  // namespace duet
