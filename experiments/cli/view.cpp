// duet view: one run as a self-contained 3-D page (experiments/view.hpp).
#include <cstdio>
#include <memory>

#include "core/json_io.hpp"
#include "core/file_rules.hpp"
#include "experiments/cli/command.hpp"
#include "experiments/view.hpp"

namespace duet {

CommandAction declare_view(CLI::App& c) {
  auto o = std::make_shared<ViewOptions>();
  c.add_option("--trajectory", o->trajectory, "a trajectory file (duet run --trajectories DIR writes one per run)");
  c.add_option("--instances", o->instances, "or: the instances file of a results file, to re-run one run with trajectories");
  c.add_option("--results", o->results, "the results file whose run is re-run (its header gives every parameter)");
  c.add_option("--instance", o->instance, "the run's instance id");
  c.add_option("--method", o->method, "the run's method");
  c.add_option("--out", o->out, "HTML page to write")->required();
  return [o] {
    const bool rerun = !o->instances.empty() || !o->results.empty() || !o->instance.empty() || !o->method.empty();
    if (o->trajectory.empty() == !rerun)
      throw InputError("--trajectory", "", "give either --trajectory FILE or --instances, --results, --instance and --method");
    if (rerun) {
      for (const auto& [flag, value] : {std::pair{"--instances", &o->instances}, {"--results", &o->results},
                                        {"--instance", &o->instance}, {"--method", &o->method}})
        if (value->empty()) throw InputError(flag, "", "is needed to re-run a run (with --instances, --results, --instance and --method)");
    }
    check_output("--out", o->out, OutputKind::file, {o->trajectory, o->instances, o->results});
    const std::string note = write_view_page(*o);
    if (!note.empty()) std::fprintf(stderr, "duet view: warning: %s\n", note.c_str());
    std::fprintf(stderr, "duet: wrote %s (open it in a browser; it needs no network)\n", o->out.c_str());
    return 0;
  };
}

}  // namespace duet
