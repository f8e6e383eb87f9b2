// duet durations: fit or check MAKESPAN's duration model (experiments/durations.hpp).
#include <cstdio>
#include <memory>

#include "core/json_io.hpp"
#include "core/file_rules.hpp"
#include "experiments/cli/command.hpp"
#include "experiments/durations.hpp"

namespace duet {

CommandAction declare_durations(CLI::App& c) {
  struct Options {
    DurationsOptions durations;
    std::vector<std::string> results, instances;
    std::string model;
  };
  auto o = std::make_shared<Options>();
  c.add_option("--results", o->results, "results file with motion (repeatable; each with its --instances)");
  c.add_option("--instances", o->instances, "the instances file of each --results, in the same order");
  c.add_option("--study", o->durations.studies, "a study folder: every results file of it (repeatable)");
  c.add_option("--model", o->model, "check this model (duet.duration-model/1) instead of fitting one");
  c.add_option("--out", o->durations.out, "the model with its accuracy (JSON)")->required();
  return [o] {
    if (o->results.size() != o->instances.size())
      throw InputError("--instances", "", "expected one per --results (" + std::to_string(o->results.size()) +
                                              " results, " + std::to_string(o->instances.size()) + " instances)");
    std::vector<std::string> inputs = o->results;
    inputs.insert(inputs.end(), o->instances.begin(), o->instances.end());
    inputs.push_back(o->model);
    for (const std::string& study : o->durations.studies) inputs.push_back(study + "/study.json");
    check_output("--out", o->durations.out, OutputKind::file, inputs);
    for (std::size_t i = 0; i < o->results.size(); ++i) o->durations.runs.push_back({o->results[i], o->instances[i]});
    if (!o->model.empty()) o->durations.model = o->model;
    const nlohmann::json report = durations_report(o->durations);
    write_file_atomic(o->durations.out, dump_pretty(report));
    std::fprintf(stderr, "duet durations: %s on %zu single-action steps of %zu runs; wrote %s\n",
                 o->durations.model ? "checked the model" : "fitted the model",
                 report["single_action_steps"].get<std::size_t>(), report["runs"].get<std::size_t>(),
                 o->durations.out.c_str());
    return 0;
  };
}

}  // namespace duet
