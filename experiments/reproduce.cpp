#include "experiments/reproduce.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <array>
#include <map>
#include <sstream>

#include "core/json_io.hpp"
#include "core/sampler.hpp"
#include "experiments/sweep.hpp"
#include "planners/allocation/registry.hpp"

namespace duet {
namespace {

constexpr int kSizes[] = {12, 16, 20};
constexpr int kInstancesPerSize = 30;

struct Stat {
  double sum = 0, sum2 = 0;
  int n = 0;
  void add(double v) { sum += v; sum2 += v * v; ++n; }
  std::string cell(double scale = 1.0, int digits = 2) const {
    if (n == 0) return "–";
    const double mean = sum / n;
    const double var = n > 1 ? std::max(0.0, (sum2 - n * mean * mean) / (n - 1)) : 0.0;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f (%.*f)", digits, mean * scale, digits, std::sqrt(var) * scale);
    return buf;
  }
};

// A task-level summary in the layout of the paper's Table I.
std::string summary_table(const std::string& dir, const std::vector<std::string>& methods) {
  std::string md = "| N | method | #switching | switching rate (%) | #objects relocated | success (%) | #replanning |"
                   " TAMP time (s) | TAMP time per task (s) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (int n : kSizes) {
    const std::string path = dir + "/results-n" + std::to_string(n) + ".jsonl";
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);  // header
    std::map<std::string, std::array<Stat, 7>> stats;
    while (std::getline(in, line)) {
      const auto r = nlohmann::json::parse(line);
      auto& s = stats[r["method"].get<std::string>()];
      const bool ok = r["success"].get<bool>();
      if (ok) {
        s[0].add(r["switches"].get<double>());
        if (!r["switching_rate"].is_null()) s[1].add(r["switching_rate"].get<double>());
        s[2].add(r["relocated"].get<double>());
      }
      s[3].add(ok ? 1.0 : 0.0);
      s[4].add(r["replans"].get<double>());
      s[5].add(r["tamp_time_s"].get<double>());
      if (r["tamp_time_per_task_s"].is_number()) s[6].add(r["tamp_time_per_task_s"].get<double>());
    }
    for (const std::string& m : methods) {
      auto& s = stats[m];
      md += "| " + std::to_string(n) + " | " + find_allocator(m)->label + " | " + s[0].cell() + " | " +
            s[1].cell(100.0, 1) + " | " + s[2].cell() + " | " + s[3].cell(100.0, 1) + " | " + s[4].cell() + " | " +
            s[5].cell(1.0, 3) + " | " + s[6].cell(1.0, 3) + " |\n";
    }
  }
  return md;
}

}  // namespace

int run_reproduce(const ReproduceOptions& options) {
  std::filesystem::create_directories(options.out);
  const Scene scene = *scene_preset("paper");
  std::vector<std::string> methods;
  for (const AllocatorInfo& info : allocator_registry()) methods.push_back(info.name);
  int exit_status = 0;
  for (int n : kSizes) {
    const std::string instances = options.out + "/instances-n" + std::to_string(n) + ".json";
    const std::string results = options.out + "/results-n" + std::to_string(n) + ".jsonl";
    write_file_atomic(instances, dump_pretty(instances_to_json(generate_instances(scene, n, kInstancesPerSize, kProtocolSeed))));
    SweepOptions sweep;
    sweep.instances_path = instances;
    sweep.methods = methods;
    sweep.motion = options.motion;
    sweep.workers = options.workers;
    sweep.resume = true;
    sweep.out = results;
    std::fprintf(stderr, "duet reproduce: N = %d\n", n);
    const SweepSummary s = run_sweep(sweep);
    if (s.errors > 0) exit_status = 1;
  }
  const std::string table = summary_table(options.out, methods);
  const std::string title = options.motion == "none"
                                ? "# Paper protocol at task level (no motion, no makespan)\n\n"
                                : "# Paper protocol with motion (RRTConnect); makespan arrives with timing\n\n";
  write_file_atomic(options.out + "/summary.md", title + table);
  std::printf("%s", table.c_str());
  return exit_status;
}

}  // namespace duet
