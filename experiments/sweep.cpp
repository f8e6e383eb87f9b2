#include "experiments/sweep.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <filesystem>
#include <map>
#include <set>
#include <mutex>
#include <sstream>
#include <thread>

#include "core/json_io.hpp"
#include "core/random.hpp"
#include "experiments/build_info.hpp"
#include "planners/allocation/registry.hpp"
#include "planners/motion/reachability.hpp"

namespace duet {

using nlohmann::json;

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

json comparable_header(json header) {
  header.erase("host");
  header.erase("date");
  if (header.contains("instances") && header["instances"].is_object()) header["instances"].erase("file");
  return header;
}

ResultsFile read_results_file(const std::string& path) {
  const std::string text = read_text_file(path);
  if (text.empty()) throw InputError(path, "", "is empty");
  ResultsFile file;
  std::size_t pos = 0;
  for (int line_no = 1; pos < text.size(); ++line_no) {
    const std::size_t end = text.find('\n', pos);
    const bool complete = end != std::string::npos;
    std::string line = text.substr(pos, complete ? end - pos : std::string::npos);
    pos = complete ? end + 1 : text.size();
    const std::string where = "/line/" + std::to_string(line_no);
    json record;
    try {
      record = json::parse(line);
    } catch (const json::exception&) {
      if (!complete) {  // the line in flight when a sweep was killed (even the header)
        file.unfinished = true;
        break;
      }
      throw InputError(path, where, "not a JSON record");
    }
    if (line_no == 1) {
      if (!record.is_object() || record.value("format", "") != kResultsFormat || !record.contains("header") ||
          !record["header"].is_object())
        throw InputError(path, where, "not a duet.results/1 file");
      file.header = std::move(record["header"]);
      continue;
    }
    if (!record.is_object() || !record.value("instance", json()).is_string() ||
        !record.value("method", json()).is_string() || !record.value("success", json()).is_boolean() ||
        !record.contains("failure"))
      throw InputError(path, where, "not a run record");
    file.runs.push_back({line_no, std::move(line), std::move(record)});
  }
  return file;
}

std::string header_difference(const json& a, const json& b) {
  const json patch = json::diff(a, b);
  return patch.empty() ? "/header" : "/header" + patch[0]["path"].get<std::string>();
}

void parse_shard(const std::string& text, int& index, int& count) {
  const std::size_t slash = text.find('/');
  const auto number = [&](const std::string& part, int& value) {
    if (part.empty() || part.size() > 6 || part.find_first_not_of("0123456789") != std::string::npos) return false;
    value = std::stoi(part);
    return true;
  };
  if (slash == std::string::npos || !number(text.substr(0, slash), index) || !number(text.substr(slash + 1), count) ||
      count < 1 || index >= count)
    throw InputError("--shard", "", "expected i/n with 0 <= i < n, got \"" + text + "\"");
}

json results_header(const InstanceSet& set, const SweepOptions& options) {
  json methods = json::array();
  for (const std::string& name : options.methods) {
    const AllocatorInfo* info = find_allocator(name);
    methods.push_back({{"name", info->name}, {"label", info->label}, {"offline", info->offline}});
  }
  json seeds = json::array();
  for (const Instance& inst : set.instances)
    seeds.push_back({{"instance", inst.id}, {"seed", inst.seed}});
  const std::string canonical = instances_to_json(set).dump();
  json header = {{"scene", scene_to_json(set.scene)},
                 {"instances", {{"file", std::filesystem::path(options.instances_path).lexically_normal().string()},
                                {"count", set.instances.size()},
                                {"digest", hash_name(canonical)},
                                {"generator", {{"seed", set.generator.seed}, {"objects", set.generator.objects},
                                               {"count", set.generator.count}}}}},
                 {"methods", methods},
                 {"parameters", {{"motion", options.motion},
                                 {"time_limit_s", options.run.time_limit_s},
                                 {"max_replans", options.run.max_replans}}},
                 {"seeds", {{"generator", set.generator.seed},
                            {"instances", seeds},
                            {"runs", "derive_seed(instance seed, fnv1a64(method))"}}}};
  if (options.shard_count > 1) header["shard"] = {{"index", options.shard_index}, {"count", options.shard_count}};
  header.update(build_info());
  header.update(host_info());
  return header;
}

namespace {

using RunKey = std::pair<std::string, std::string>;  // (instance id, method)

bool internal_error(const json& r) {
  return r["failure"].is_string() && r["failure"].get<std::string>().rfind("internal error", 0) == 0;
}

// Opens a results file for writing without following a symlink at its name
// (O_NOFOLLOW): `flags` is O_CREAT | O_EXCL (a new file), O_TRUNC (an empty
// file started afresh) or O_APPEND (resume).  nullptr on failure.
std::FILE* open_results_file(const std::string& path, int flags, const char* mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NOFOLLOW | O_CLOEXEC | flags, 0666);
  if (fd < 0) return nullptr;
  std::FILE* file = ::fdopen(fd, mode);
  if (!file) ::close(fd);
  return file;
}

// Reads a results file left by an earlier (possibly killed) sweep.
std::map<RunKey, std::string> read_finished(const std::string& path, const json& expected_header,
                                           const std::set<RunKey>& in_sweep) {
  const ResultsFile file = read_results_file(path);
  if (file.unfinished) std::fprintf(stderr, "duet: %s: dropping the unfinished last line\n", path.c_str());
  if (file.header.is_null()) return {};  // killed while writing its header: start afresh
  if (comparable_header(file.header) != comparable_header(expected_header))
    throw InputError(path, header_difference(comparable_header(expected_header), comparable_header(file.header)),
                     "differs: the file was written for other inputs, parameters, shard or build; "
                     "resume needs the same ones (or remove the file)");
  std::map<RunKey, std::string> finished;
  for (const ResultsFile::Run& run : file.runs) {
    const RunKey key{run.record["instance"].get<std::string>(), run.record["method"].get<std::string>()};
    if (!in_sweep.count(key))
      throw InputError(path, "/line/" + std::to_string(run.line),
                       "holds run " + key.first + " / " + key.second + ", which is not in this sweep or shard");
    if (internal_error(run.record)) continue;  // run again
    finished[key] = run.text;
  }
  return finished;
}

// Runs done of total, elapsed, estimated time left, failures so far; counted
// over the whole job when the sweep is one of several (ProgressBase).
class Progress {
 public:
  Progress(bool enabled, int total, const SweepOptions::ProgressBase* base)
      : enabled_(enabled), tty_(isatty(2) != 0), total_(total), base_(base ? *base : SweepOptions::ProgressBase{}) {
    if (base_.total == 0) base_.total = total;
  }
  void update(int done, int failures, bool final = false) {
    if (!enabled_) return;
    const int all_done = base_.done + done, all_total = base_.total;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - base_.start).count();
    // On a terminal: one line, redrawn.  In a log: a line per quarter of this sweep.
    const int bucket = total_ > 0 ? done * 4 / total_ : 4;
    if (!tty_ && bucket == last_bucket_) return;
    last_bucket_ = bucket;
    const int ran = base_.ran + done - done0_;  // runs computed in this process
    const double eta = ran > 0 ? elapsed / ran * (all_total - all_done) : 0.0;
    std::fprintf(stderr, "%sruns %d/%d, %.1f s elapsed, ~%.0f s left, %d failed%s", tty_ ? "\r" : "", all_done,
                 all_total, elapsed, eta, base_.failed + failures, tty_ && !final ? "   " : "\n");
    std::fflush(stderr);
  }
  void start_at(int done) { done0_ = done; }

 private:
  bool enabled_, tty_;
  int total_, done0_ = 0, last_bucket_ = -1;
  SweepOptions::ProgressBase base_;
};

}  // namespace

json trajectory_to_json(const RunRecord& r, const Scene& scene, const Instance& instance) {
  const int robot_count = scene.robot_count();
  json steps = json::array();
  for (std::size_t s = 0; s < r.motions.size(); ++s) {
    const StepMotion& m = r.motions[s];
    json actions = json::array(), moving = json::array(), carrying = json::object();
    for (std::size_t k = 0; k < m.actions.size(); ++k) {
      const Action& a = m.actions[k];
      json action = {{"robot", a.robot}, {"action", action_name(a.kind)}, {"object", a.object}};
      if (a.kind == ActionKind::standby_carrying || a.kind == ActionKind::standby_empty)
        action["carrying"] = a.kind == ActionKind::standby_carrying;
      if (a.kind == ActionKind::place) action["slot"] = m.slots[k];
      actions.push_back(action);
      moving.push_back(a.robot);
    }
    for (int robot = 1; robot <= robot_count; ++robot) {
      const int c = m.carrying[static_cast<std::size_t>(robot - 1)];
      carrying[std::to_string(robot)] = c >= 0 ? json(c) : json(nullptr);
    }
    steps.push_back({{"step", s}, {"actions", actions}, {"moving", moving}, {"objects_present", m.present},
                     {"carrying", carrying}, {"duration_s", m.duration_s}, {"samples", m.samples}});
  }
  const json inst = instance_to_json(instance);
  json out = {{"format", "duet.trajectory/2"}, {"instance", r.instance}, {"method", r.method}, {"success", r.success},
              {"timed", true}, {"scene", scene_to_json(scene)}, {"objects", inst["objects"]}, {"target", instance.target},
              {"sample", "[t (s, from the step's start), robot 1 q1..q7, robot 2 q1..q7], at most 10 ms apart"},
              {"steps", steps}};
  if (r.makespan_s) out["makespan_s"] = *r.makespan_s;
  return out;
}

SweepSummary run_sweep(const SweepOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  // Everything is validated before the results file is touched.
  if (options.motion != "none" && options.motion != "rrtconnect")
    throw InputError("--motion", "", "unknown motion planner \"" + options.motion + "\" (known: rrtconnect, none)");
  if (options.workers < 1 || options.workers > 256) throw InputError("--workers", "", "expected 1 to 256");
  if (options.shard_count < 1 || options.shard_index < 0 || options.shard_index >= options.shard_count)
    throw InputError("--shard", "", "expected i/n with 0 <= i < n");
  for (const std::string& m : options.methods)
    if (!find_allocator(m)) throw InputError("--methods", "", "unknown method \"" + m + "\"");
  if (!(std::isfinite(options.run.time_limit_s) && options.run.time_limit_s > 0.0))
    throw InputError("--time-limit", "", "expected a finite positive number of seconds");
  const InstanceSet set = load_instances(options.instances_path);
  check_standby_clear(set.scene, options.instances_path, "/scene");
  const json header = results_header(set, options);
  const json header_record = {{"format", kResultsFormat}, {"header", header}};

  std::error_code ec;
  // A symlink at --out is refused, dangling or not: results are never
  // written through one (its target would be created or overwritten).
  const std::filesystem::file_status out_status = std::filesystem::symlink_status(options.out, ec);
  if (std::filesystem::is_symlink(out_status))
    throw InputError(options.out, "", "is a symbolic link; results are never written through one (give the file itself)");
  // An empty file is what a sweep killed before its header leaves: start afresh.
  const bool empty = std::filesystem::is_regular_file(out_status) && std::filesystem::file_size(options.out, ec) == 0;
  const bool exists = std::filesystem::exists(out_status) && !empty;
  const std::filesystem::path parent = std::filesystem::path(options.out).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
    throw InputError(options.out, "", "its folder does not exist");
  if (std::filesystem::is_directory(out_status)) throw InputError(options.out, "", "is a folder, not a file");
  if (!options.trajectories.empty() && options.motion == "none")
    throw InputError("--trajectories", "", "needs motion (not --motion none)");

  struct Job {
    std::size_t instance;
    std::size_t method;
  };
  std::vector<Job> slice;  // this shard's runs, in canonical order
  std::set<RunKey> in_slice;
  for (std::size_t i = 0; i < set.instances.size(); ++i)
    for (std::size_t m = 0; m < options.methods.size(); ++m)
      if ((i * options.methods.size() + m) % static_cast<std::size_t>(options.shard_count) ==
          static_cast<std::size_t>(options.shard_index)) {
        slice.push_back({i, m});
        in_slice.insert({set.instances[i].id, options.methods[m]});
      }
  std::map<RunKey, std::string> finished;
  if (options.resume && exists) {
    finished = read_finished(options.out, header, in_slice);
  } else if (exists) {
    throw InputError(options.out, "", "already exists; pass --resume to continue it, or remove it");
  }
  // Only now, with every input checked, may the trajectories folder appear.
  if (!options.trajectories.empty()) {
    // Trajectory files are named <instance id>__<method>.json: ids are checked
    // on load (instance_from_json), method names come from the registry.
    for (const std::string& m : options.methods)
      if (!is_safe_file_name(m)) throw std::logic_error("method name \"" + m + "\" is not a safe file name");
    std::filesystem::create_directories(options.trajectories, ec);
    if (!std::filesystem::is_directory(options.trajectories, ec))
      throw InputError(options.trajectories, "", "cannot be created as a folder");
  }
  const std::size_t total = slice.size();
  std::vector<Job> jobs;
  for (const Job& job : slice)
    if (!finished.count({set.instances[job.instance].id, options.methods[job.method]})) jobs.push_back(job);

  SweepSummary summary;
  summary.total = static_cast<int>(total);
  summary.resumed = static_cast<int>(finished.size());

  // Append as runs finish (a killed sweep loses only the runs in flight).
  std::FILE* file = nullptr;
  if (options.resume && exists) {
    // Drop an unfinished last line before appending.
    std::string kept = header_record.dump() + "\n";
    for (const auto& [key, line] : finished) kept += line + "\n";
    write_file_atomic(options.out, kept);
    file = open_results_file(options.out, O_APPEND, "ab");
  } else {
    file = open_results_file(options.out, empty ? O_TRUNC : O_CREAT | O_EXCL, "wb");
    if (file) {
      std::fputs((header_record.dump() + "\n").c_str(), file);
      std::fflush(file);
    }
  }
  if (!file) throw InputError(options.out, "", "cannot be written");

  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  Progress progress(options.progress, summary.total, options.progress_base);
  progress.start_at(summary.resumed);
  int done = summary.resumed, failures = 0, errors = 0;
  for (const auto& [key, line] : finished)
    if (!json::parse(line).value("success", false)) ++failures;
  std::map<RunKey, std::string> results = finished;

  auto worker = [&] {
    for (std::size_t j = next++; j < jobs.size(); j = next++) {
      const Instance& inst = set.instances[jobs[j].instance];
      const std::string& method = options.methods[jobs[j].method];
      json record;
      bool error = false;
      try {
        RunOptions run = options.run;
        run.motion = options.motion == "rrtconnect" ? MotionMode::planned : MotionMode::none;
        run.keep_motions = !options.trajectories.empty();
        const RunRecord result = run_pipeline(set.scene, inst, method, run);
        record = run_record_to_json(result);
        if (run.keep_motions)
          write_file_atomic(options.trajectories + "/" + inst.id + "__" + method + ".json",
                            trajectory_to_json(result, set.scene, inst).dump() + "\n");
      } catch (const std::exception& e) {
        RunRecord failed;
        failed.instance = inst.id;
        failed.objects = inst.object_count();
        failed.method = method;
        failed.failure = RunFailure{Failure::internal_error, std::string(": ") + e.what()};
        record = run_record_to_json(failed);
        error = true;
      }
      const std::string line = record.dump();
      std::lock_guard<std::mutex> lock(mutex);
      std::fputs((line + "\n").c_str(), file);
      std::fflush(file);
      results[{inst.id, method}] = line;
      ++done;
      if (!record["success"].get<bool>()) ++failures;
      if (error) {
        ++errors;
        std::fprintf(stderr, "\nduet: %s / %s: %s\n", inst.id.c_str(), method.c_str(),
                     record["failure"].get<std::string>().c_str());
      }
      progress.update(done, failures);
    }
  };
  const int threads = std::min<int>(options.workers, std::max<int>(1, static_cast<int>(jobs.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  std::fclose(file);
  progress.update(done, failures, true);

  // Canonical order, atomically.
  std::string text = header_record.dump() + "\n";
  for (const Job& job : slice) text += results.at({set.instances[job.instance].id, options.methods[job.method]}) + "\n";
  write_file_atomic(options.out, text);

  summary.ran = static_cast<int>(jobs.size());
  summary.failures = failures;
  summary.errors = errors;
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace duet
