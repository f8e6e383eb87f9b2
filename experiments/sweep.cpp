#include "experiments/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "core/json_io.hpp"
#include "core/random.hpp"
#include "experiments/build_info.hpp"
#include "experiments/runner.hpp"
#include "planners/allocation/registry.hpp"
#include "planners/motion/planner_registry.hpp"
#include "planners/motion/reachability.hpp"

namespace duet {

using nlohmann::json;

namespace {

RunOptions run_options(const SweepOptions& options) {
  RunOptions run = options.run;
  run.motion = motion_mode(options.motion);
  if (run.motion == MotionMode::planned) run.planner.planner = options.motion;
  return run;
}

// The values in force of a method's declared parameters.
ParameterValues method_values(const SweepOptions& options, const AllocatorInfo& info) {
  const auto given = options.run.method_parameters.find(info.name);
  return given != options.run.method_parameters.end() ? given->second : allocator_parameters(info);
}

}  // namespace

void set_parameters(SweepOptions& options, const std::vector<std::string>& assignments) {
  std::map<std::string, std::string> given;  // NAME.KEY -> the assignment that set it
  for (const std::string& text : assignments) {
    const std::size_t dot = text.find('.'), equals = text.find('=');
    if (dot == std::string::npos || equals == std::string::npos || dot == 0 || equals < dot + 2)
      throw InputError("--param", "", "expected NAME.KEY=VALUE (NAME a method or the motion planner), got \"" + text + "\"");
    const std::string name = text.substr(0, dot), key = text.substr(dot + 1, equals - dot - 1),
                      value = text.substr(equals + 1);
    // The last one winning silently would hide a typo in a sweep script.
    const auto [earlier, first] = given.try_emplace(name + "." + key, text);
    if (!first) throw InputError("--param", "", "\"" + earlier->second + "\" and \"" + text + "\" set the same parameter: give it once");
    try {
      if (const AllocatorInfo* method = find_allocator(name)) {
        if (std::find(options.methods.begin(), options.methods.end(), name) == options.methods.end())
          throw std::invalid_argument("method \"" + name + "\" is not among --methods");
        auto [it, fresh] = options.run.method_parameters.try_emplace(name, allocator_parameters(*method));
        it->second.set(key, value);
      } else if (const PlannerInfo* planner = find_planner(name)) {
        if (options.motion != name)
          throw std::invalid_argument("planner \"" + name + "\" is not the run's (--motion " + options.motion + ")");
        if (options.run.planner.parameters.specs().empty()) options.run.planner.parameters = planner_parameters(*planner);
        options.run.planner.parameters.set(key, value);
      } else {
        throw std::invalid_argument("\"" + name + "\" is neither a method (" + allocator_names() +
                                    ") nor a motion planner (" + planner_names() + ")");
      }
    } catch (const std::invalid_argument& e) {
      throw InputError("--param", "", text + ": " + e.what());
    }
  }
}

std::vector<std::string> parse_methods(const std::string& list) {
  if (list.empty()) throw InputError("--methods", "", "no method given (known: " + allocator_names() + ")");
  std::vector<std::string> methods;
  // Every field between commas, the empty ones too ("search," has two).
  for (std::size_t begin = 0;;) {
    const std::size_t comma = list.find(',', begin);
    const std::string name = list.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    if (name.empty())
      throw InputError("--methods", "", "empty method name in \"" + list +
                                            "\" (give names separated by single commas, known: " + allocator_names() +
                                            ")");
    if (!find_allocator(name))
      throw InputError("--methods", "", "unknown method \"" + name + "\" (known: " + allocator_names() + ")");
    for (const auto& m : methods)
      if (m == name) throw InputError("--methods", "", "method \"" + name + "\" given twice");
    methods.push_back(name);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return methods;
}

ResultsHeader results_header(const InstanceSet& set, const SweepOptions& options) {
  ResultsHeader h;
  h.scene = set.scene;
  h.instances.file = std::filesystem::path(options.instances_path).lexically_normal().string();
  h.instances.count = set.instances.size();
  h.instances.digest = hash_name(instances_to_json(set).dump());
  h.instances.generator = set.generator;
  for (const std::string& name : options.methods) {
    const AllocatorInfo* info = find_allocator(name);
    h.methods.push_back({info->name, info->label, info->offline, method_values(options, *info).to_json()});
  }
  h.motion = options.motion;
  if (motion_mode(options.motion) == MotionMode::planned) {
    const RunOptions run = run_options(options);
    h.planner = {{"name", run.planner.planner}, {"parameters", resolved_parameters(run.planner).to_json()}};
  }
  h.time_limit_s = options.run.time_limit_s;
  h.max_replans = options.run.max_replans;
  for (const Instance& inst : set.instances) h.seeds.emplace_back(inst.id, inst.seed);
  h.generator_seed = set.generator.seed;
  h.shard = options.shard;
  h.build = build_info();
  const json host = host_info();
  h.host = host["host"].get<std::string>();
  h.date = host["date"].get<std::string>();
  return h;
}

namespace {

// Everything but the files: checked before anything is read or written.
void check_options(const SweepOptions& options) {
  if (motion_mode(options.motion) == MotionMode::planned && !find_planner(options.motion))
    throw InputError("--motion", "", "unknown motion planner \"" + options.motion + "\" (known: none, " + planner_names() + ")");
  if (options.workers < 1 || options.workers > 256) throw InputError("--workers", "", "expected 1 to 256");
  if (options.shard.count < 1 || options.shard.index < 0 || options.shard.index >= options.shard.count)
    throw InputError("--shard", "", "expected i/n with 0 <= i < n");
  if (options.methods.empty()) throw InputError("--methods", "", "no method given (known: " + allocator_names() + ")");
  for (const std::string& m : options.methods)
    if (!find_allocator(m)) throw InputError("--methods", "", "unknown method \"" + m + "\"");
  if (!(std::isfinite(options.run.time_limit_s) && options.run.time_limit_s > 0.0))
    throw InputError("--time-limit", "", "expected a finite positive number of seconds");
  if (!options.trajectories.empty() && motion_mode(options.motion) == MotionMode::none)
    throw InputError("--trajectories", "", "needs motion (not --motion none)");
}

// What is at --out: nothing, an empty file (a sweep killed before its
// header: start afresh) or a results file.
struct OutState {
  bool exists = false, empty = false;
};

// What sits at --out, which check_output (core/file_rules.hpp) has vetted
// before: a symlink, a folder, a device or a missing folder never gets here.
OutState check_out(const std::string& out) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::symlink_status(out, ec);
  OutState state;
  state.empty = std::filesystem::is_regular_file(status) && std::filesystem::file_size(out, ec) == 0;
  state.exists = std::filesystem::exists(status) && !state.empty;
  return state;
}

// The finished runs of a results file left by an earlier (possibly killed)
// sweep of the same inputs, by canonical index; internal errors run again.
std::map<std::size_t, ResultsLine> read_finished(const std::string& path, const ResultsHeader& expected,
                                                 const SweepPlan& plan) {
  ResultsFile file = read_results_file(path);
  if (file.unfinished) std::fprintf(stderr, "duet: %s: dropping the unfinished last line\n", path.c_str());
  if (!file.header) return {};  // killed while writing its header: start afresh
  const json want = comparable_header(expected), have = comparable_header(*file.header);
  if (want != have)
    throw InputError(path, header_difference(want, have),
                     "differs: the file was written for other inputs, parameters, shard or build; "
                     "resume needs the same ones (or remove the file)");
  std::map<RunKey, std::size_t> in_slice;
  for (std::size_t index : plan.slice()) in_slice[plan.key(index)] = index;
  std::map<std::size_t, ResultsLine> finished;
  for (ResultsLine& run : file.runs) {
    const RunKey key{run.record.instance, run.record.method};
    const auto it = in_slice.find(key);
    if (it == in_slice.end())
      throw InputError(path, "/line/" + std::to_string(run.line),
                       "holds run " + key.first + " / " + key.second + ", which is not in this sweep or shard");
    if (is_internal_error(run.record)) continue;  // run again
    finished[it->second] = std::move(run);
  }
  return finished;
}

// Appends every finished run to the file and keeps it for the final rewrite.
class Collector final : public RunObserver {
 public:
  Collector(ResultsWriter& writer, std::map<std::size_t, std::string>& lines) : writer_(writer), lines_(lines) {}
  void finished(const FinishedRun& run) override {
    writer_.append(run.line);
    lines_[run.job.index] = run.line;
    if (!run.success) ++failures;
    if (run.internal_error) ++errors;
  }
  int failures = 0, errors = 0;

 private:
  ResultsWriter& writer_;
  std::map<std::size_t, std::string>& lines_;
};

}  // namespace

SweepSummary run_sweep(const SweepOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  // Everything is validated before the results file is touched.
  check_options(options);
  const InstanceSet set = load_instances(options.instances_path);
  check_standby_clear(set.scene, options.instances_path, "/scene");
  const ResultsHeader header = results_header(set, options);
  check_output("--out", options.out, OutputKind::results, {options.instances_path});
  if (!options.trajectories.empty())
    check_output("--trajectories", options.trajectories, OutputKind::folder, {options.instances_path, options.out});
  const OutState out = check_out(options.out);

  SweepPlan plan{header.instance_ids(), options.methods, options.shard};
  const std::vector<std::size_t> slice = plan.slice();
  std::map<std::size_t, ResultsLine> finished;
  if (options.resume && out.exists) {
    finished = read_finished(options.out, header, plan);
  } else if (out.exists) {
    throw InputError(options.out, "", "already exists; pass --resume to continue it, or remove it");
  }
  // Only now, with every input checked, may the trajectories folder appear.
  if (!options.trajectories.empty()) {
    // Trajectory files are named <instance id>__<method>.json: ids are checked
    // on load (instance_from_json), method names come from the registry.
    for (const std::string& m : options.methods)
      if (!is_safe_file_name(m)) throw std::logic_error("method name \"" + m + "\" is not a safe file name");
    // Each trajectory file is an output too: none may be a folder, a device or an input.
    std::error_code exists;
    if (std::filesystem::is_directory(options.trajectories, exists))
      for (std::size_t index : slice) {
        const auto& [instance, method] = plan.key(index);
        check_output("--trajectories", options.trajectories + "/" + instance + "__" + method + ".json", OutputKind::file,
                     {options.instances_path, options.out});
      }
    std::error_code ec;
    std::filesystem::create_directories(options.trajectories, ec);
    if (!std::filesystem::is_directory(options.trajectories, ec))
      throw InputError(options.trajectories, "", "cannot be created as a folder");
  }
  std::vector<RunJob> jobs;
  for (std::size_t index : slice)
    if (!finished.count(index))
      jobs.push_back({index, &set.instances[plan.instance_of(index)], options.methods[plan.method_of(index)]});

  std::map<std::size_t, std::string> lines;
  std::vector<std::string> kept;
  int resumed_failures = 0;
  for (const auto& [index, run] : finished) {
    lines[index] = run.text;
    kept.push_back(run.text);
    if (!run.record.success) ++resumed_failures;
  }
  // Append as runs finish (a killed sweep loses only the runs in flight).
  ResultsWriter writer = options.resume && out.exists ? ResultsWriter::resume(options.out, header, kept)
                                                      : ResultsWriter::create(options.out, header, out.empty);
  Collector collector(writer, lines);
  Progress progress(options.progress, static_cast<int>(slice.size()), static_cast<int>(finished.size()),
                    resumed_failures, options.progress_base);
  run_jobs(set.scene, jobs, RunnerOptions{options.workers, run_options(options), options.trajectories},
           {&collector, &progress});
  progress.close();

  std::vector<std::string> ordered;  // canonical order
  for (std::size_t index : slice) ordered.push_back(lines.at(index));
  writer.finish(ordered);

  SweepSummary summary;
  summary.total = static_cast<int>(slice.size());
  summary.resumed = static_cast<int>(finished.size());
  summary.ran = static_cast<int>(jobs.size());
  summary.failures = resumed_failures + collector.failures;
  summary.errors = collector.errors;
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace duet
