#include "experiments/reproduce.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sys/wait.h>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <array>
#include <map>
#include <sstream>
#include <thread>

#include "core/json_io.hpp"
#include "core/sampler.hpp"
#include "experiments/build_info.hpp"
#include "experiments/sweep.hpp"
#include "planners/allocation/registry.hpp"

namespace duet {
namespace {

constexpr int kSizes[] = {12, 16, 20};
constexpr int kInstancesPerSize = 30;
constexpr const char* kPaperMethods[] = {"search", "greedy", "distance", "random"};


std::string shell_quote(const std::string& s) {
  std::string q(1, '\'');
  for (char c : s) {
    if (c == '\'') q.append("'\\''");
    else q.push_back(c);
  }
  q.push_back('\'');
  return q;
}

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

// analysis/report.py: $DUET_ANALYSIS, else the installed copy beside the
// binary, else the source tree this binary was built from.
std::string find_report_script() {
  if (const char* env = std::getenv("DUET_ANALYSIS")) return env;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / "share/duet/analysis/report.py";
    if (std::filesystem::exists(installed, ec)) return installed.string();
  }
  return std::string(DUET_SOURCE_DIR) + "/analysis/report.py";
}

std::string python_interpreter() {
  if (const char* env = std::getenv("DUET_PYTHON")) return env;
  // Debian's interpreter sees Debian's numpy/scipy/matplotlib; a pyenv
  // python3 earlier on PATH would not.
  std::error_code ec;
  return std::filesystem::exists("/usr/bin/python3", ec) ? "/usr/bin/python3" : "python3";
}

}  // namespace

int run_reproduce(const ReproduceOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::error_code ec;
  if (std::filesystem::exists(options.out, ec) && !std::filesystem::is_directory(options.out, ec))
    throw InputError(options.out, "", "is not a folder; --out names the folder to write the protocol into");
  std::filesystem::create_directories(options.out, ec);
  if (!std::filesystem::is_directory(options.out, ec)) throw InputError(options.out, "", "cannot be created as a folder");
  const Scene scene = *scene_preset("paper");
  // The paper's four methods, whatever else the registry holds.
  const std::vector<std::string> methods(std::begin(kPaperMethods), std::end(kPaperMethods));
  int exit_status = 0;

  // Every instance set first, so that the progress line counts the whole protocol.
  for (int n : kSizes) {
    const std::string instances = options.out + "/instances-n" + std::to_string(n) + ".json";
    write_file_atomic(instances, dump_pretty(instances_to_json(generate_instances(scene, n, kInstancesPerSize, kProtocolSeed))));
  }
  ProgressBase base;
  base.start = start;
  base.total = static_cast<int>(std::size(kSizes)) * kInstancesPerSize * static_cast<int>(methods.size());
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
  // Tables, statistics and figures (analysis/, Python).
  std::string command = shell_quote(python_interpreter());
  for (const std::string& arg : {find_report_script(), std::string("--out"), options.out}) {
    command.push_back(' ');
    command.append(arg == "--out" ? arg : shell_quote(arg));
  }
  for (const std::string& f : results_files) {
    command.push_back(' ');
    command.append(shell_quote(f));
  }
  std::fprintf(stderr, "duet reproduce: tables and figures: %s\n", command.c_str());
  std::fflush(stdout);
  std::fflush(stderr);
  const int analysis = std::system((command + " >&2").c_str());
  if (analysis != 0) {
    const std::string how = analysis == -1            ? "could not be started"
                            : WIFEXITED(analysis)     ? "exited with status " + std::to_string(WEXITSTATUS(analysis))
                            : WIFSIGNALED(analysis)   ? "was killed by signal " + std::to_string(WTERMSIG(analysis))
                                                      : "failed";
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
  info["protocol"] = {{"objects", kSizes}, {"instances_per_size", kInstancesPerSize}, {"seed", kProtocolSeed},
                      {"methods", methods}, {"time_limit_s", RunOptions{}.time_limit_s}};
  info["sweeps"] = sweeps;
  info["runs_wall_s"] = runs_wall_s;
  info["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_file_atomic(options.out + "/run-info.json", info.dump(1) + "\n");
  std::fprintf(stderr, "duet reproduce: %d runs and the analysis in %.0f s; see %s/report.md\n", base.total,
               info["wall_s"].get<double>(), options.out.c_str());
  return exit_status;
}

}  // namespace duet
