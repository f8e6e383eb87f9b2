// duet view: one run as a self-contained 3-D page (experiments/view.hpp).
#include <cstdio>
#include <memory>
#include <string>

#include "core/json_io.hpp"
#include "core/file_rules.hpp"
#include "experiments/cli/command.hpp"
#include "experiments/view.hpp"
#include "experiments/view_assets.hpp"

namespace duet {

CommandAction declare_view(CLI::App& c) {
  auto o = std::make_shared<ViewOptions>();
  c.add_option("--trajectory", o->trajectory, "a trajectory file (duet run --trajectories DIR writes one per run)");
  c.add_option("--instances", o->instances, "or: the instances file of a results file, to re-run one run with trajectories");
  c.add_option("--results", o->results, "the results file whose run is re-run (its header gives every parameter)");
  c.add_option("--instance", o->instance, "the run's instance id");
  c.add_option("--method", o->method, "the run's method");
  auto replan = std::make_shared<int>(0);
  CLI::Option* replan_option =
      c.add_option("--replan", *replan,
                   "with the re-run: show entry K of the run's replan_log, a failed pick (its nearest colliding IK solution)");
  c.add_option("--out", o->out, "HTML page to write")->required();
  return [o, replan, replan_option] {
    if (!view_assets::available())
      throw InputError("duet view", "", "this build has no 3-D viewer (configured with -DDUET_BUILD_VIEW=OFF)");
    const bool rerun = !o->instances.empty() || !o->results.empty() || !o->instance.empty() || !o->method.empty();
    if (o->trajectory.empty() == !rerun)
      throw InputError("--trajectory", "", "give either --trajectory FILE or --instances, --results, --instance and --method");
    if (rerun) {
      for (const auto& [flag, value] : {std::pair{"--instances", &o->instances}, {"--results", &o->results},
                                        {"--instance", &o->instance}, {"--method", &o->method}})
        if (value->empty()) throw InputError(flag, "", "is needed to re-run a run (with --instances, --results, --instance and --method)");
    }
    if (replan_option->count() > 0) {
      if (!rerun)
        throw InputError("--replan", "", "needs the re-run of a results file (--instances, --results, --instance and "
                                         "--method): a trajectory file has no replan_log");
      if (*replan < 0)
        throw InputError("--replan", "", "expected an index into the run's replan_log (0, 1, ...), found " + std::to_string(*replan));
      o->replan = *replan;
    }
    check_output("--out", o->out, OutputKind::file, {o->trajectory, o->instances, o->results});
    const std::string note = write_view_page(*o);
    if (!note.empty()) std::fprintf(stderr, "duet view: warning: %s\n", note.c_str());
    std::fprintf(stderr, "duet: wrote %s (open it in a browser; it needs no network)\n", o->out.c_str());
    return 0;
  };
}

}  // namespace duet
