#include "experiments/reproduce.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <array>
#include <map>
#include <sstream>
#include <thread>

#include "core/json_io.hpp"
#include "core/sampler.hpp"
#include "experiments/analysis_call.hpp"
#include "experiments/build_info.hpp"
#include "experiments/sweep.hpp"
#include "experiments/view.hpp"
#include "experiments/view_assets.hpp"
#include "planners/allocation/registry.hpp"

namespace duet {
namespace {

constexpr int kSizes[] = {12, 16, 20};
constexpr const char* kViewMethods[] = {"search", "distance"};  // the runs shown as 3-D pages


std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos) {
      std::string m = line.substr(line.find(':') + 1);
      m.erase(0, m.find_first_not_of(' '));
      return m;
    }
  return "unknown";
}

}  // namespace

int run_reproduce(const ReproduceOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::error_code ec;
  if (std::filesystem::exists(options.out, ec) && !std::filesystem::is_directory(options.out, ec))
    throw InputError(options.out, "", "is not a folder; --out names the folder to write the protocol into");
  std::filesystem::create_directories(options.out, ec);
  if (!std::filesystem::is_directory(options.out, ec)) throw InputError(options.out, "", "cannot be created as a folder");
  const Scene scene = load_scene(options.scene);
  // The paper's four methods, whatever else the registry holds.
  const std::vector<std::string> methods = paper_methods();
  int exit_status = 0;

  // Every instance set first, so that the progress line counts the whole protocol.
  std::vector<std::string> first_ids;  // the first instance of each N, for the 3-D pages
  for (int n : kSizes) {
    const std::string instances = options.out + "/instances-n" + std::to_string(n) + ".json";
    const InstanceSet set = generate_instances(scene, n, options.count, kProtocolSeed);
    first_ids.push_back(set.instances.at(0).id);
    write_file_atomic(instances, dump_pretty(instances_to_json(set)));
  }
  ProgressBase base;
  base.start = start;
  base.total = static_cast<int>(std::size(kSizes)) * options.count * static_cast<int>(methods.size());
  nlohmann::json sweeps = nlohmann::json::array();
  std::vector<std::string> results_files;
  for (int n : kSizes) {
    SweepOptions sweep;
    sweep.instances_path = options.out + "/instances-n" + std::to_string(n) + ".json";
    sweep.methods = methods;
    sweep.motion = options.motion;
    sweep.workers = options.workers;
    sweep.resume = true;
    sweep.out = options.out + "/results-n" + std::to_string(n) + ".jsonl";
    sweep.progress_base = &base;
    std::fprintf(stderr, "duet reproduce: N = %d\n", n);
    const SweepSummary s = run_sweep(sweep);
    base.done += s.total;
    base.failed += s.failures;
    base.ran += s.ran;
    if (s.errors > 0) exit_status = 1;
    results_files.push_back(sweep.out);
    sweeps.push_back({{"objects", n}, {"runs", s.total}, {"resumed", s.resumed}, {"unsuccessful", s.failures},
                      {"wall_s", s.wall_s}});
  }
  const double runs_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // 3-D pages of a few runs (duet view): the first instance of each N, by
  // SEARCH and DISTANCE, re-run with trajectories (runs are deterministic).
  nlohmann::json views = nlohmann::json::array();
  if (motion_mode(options.motion) == MotionMode::planned && view_assets::available()) {  // not in builds without the viewer
    std::filesystem::create_directories(options.out + "/views", ec);
    for (std::size_t i = 0; i < std::size(kSizes); ++i) {
      const std::string n = std::to_string(kSizes[i]), &id = first_ids[i];
      const std::string instances = options.out + "/instances-n" + n + ".json";
      const std::string results = options.out + "/results-n" + n + ".jsonl";
      for (const char* method : kViewMethods) {
        std::string difference;
        const nlohmann::json trajectory = rerun_trajectory(instances, results, id, method, &difference);
        if (!difference.empty())
          std::fprintf(stderr, "duet reproduce: warning: the re-run of %s on %s differs from its record at %s\n", method,
                       id.c_str(), difference.c_str());
        const std::string page = "views/" + id + "__" + method + ".html";
        write_file_atomic(options.out + "/" + page, render_view_page(view_data(trajectory, results)));
        views.push_back(page);
      }
    }
  }
  // Tables, statistics and figures (analysis/, Python).
  std::vector<std::string> args{"--out", options.out};
  args.insert(args.end(), results_files.begin(), results_files.end());
  const std::string how = run_analysis("report.py", args, "duet reproduce: tables and figures");
  if (!how.empty()) {
    std::fprintf(stderr, "duet reproduce: the analysis %s; the results are complete in %s, "
                         "rerun the command above once it is fixed\n", how.c_str(), options.out.c_str());
    exit_status = 1;
  } else {
    // Table I, as the analysis wrote it (analysis/duet_analysis/tables.py: its one implementation).
    std::ifstream table(options.out + "/table1.md");
    std::printf("%s", std::string(std::istreambuf_iterator<char>(table), {}).c_str());
  }

  // What made these files: commit, machine, wall time.
  nlohmann::json info = build_info();
  info.update(host_info());
  info["format"] = "duet.reproduction/1";
  info["machine"] = {{"cpu", cpu_model()}, {"hardware_threads", std::thread::hardware_concurrency()}};
  info["workers"] = options.workers;
  info["motion"] = options.motion;
  info["protocol"] = {{"objects", kSizes}, {"instances_per_size", options.count}, {"scene", options.scene}, {"seed", kProtocolSeed},
                      {"methods", methods}, {"time_limit_s", RunOptions{}.time_limit_s}};
  info["sweeps"] = sweeps;
  info["views"] = views;
  info["runs_wall_s"] = runs_wall_s;
  info["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_file_atomic(options.out + "/run-info.json", info.dump(1) + "\n");
  std::fprintf(stderr, "duet reproduce: %d runs and the analysis in %.0f s; see %s/report.md\n", base.total,
               info["wall_s"].get<double>(), options.out.c_str());
  return exit_status;
}

}  // namespace duet
