// duet_bench's main: Google Benchmark's console output, then a table of old
// against new from the same run. A benchmark with the argument `fast` (or
// `analytic`) ran twice, with the implementation from before the fast check
// and the analytic timing (0) and with the current one (1); `coordinated`, a
// shared step planned as one composite path (0) and coordinated (1). Each
// pair gives one row per measure with the ratio old / new and, where DESIGN
// §11 sets one, the target.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

namespace {

struct Target {
  const char* benchmark;  // the pair's name, the switch written as `*`
  const char* measure;
  double bound;
};

// DESIGN §11, in each measure's unit.
const Target kTargets[] = {
    {"BM_CollisionCheckBothArms/fast:*", "time", 2.0},  // µs
    {"BM_IkGraspPose/fast:*", "median_ms", 0.2},
    {"BM_IkGraspPose/fast:*", "p95_ms", 2.0},
    {"BM_RRTConnectOneArm/fast:*", "median_ms", 1.0},
    {"BM_RRTConnectOneArm/fast:*", "p95_ms", 10.0},
    {"BM_MotionTwoArms/rrtconnect/fast:*", "median_ms", 2.0},
    {"BM_MotionTwoArms/rrtconnect/fast:*", "p95_ms", 20.0},
    {"BM_SharedStep/coordinated:*", "median_ms", 1.0},
    {"BM_SharedStep/coordinated:*", "p95_ms", 5.0},
    {"BM_WholeRunSearch/objects:20/fast:*", "median_s", 0.02},
    {"BM_CeresTiming/dof:7/waypoints:10/analytic:*", "time", 1.0},  // ms
};

// The name with its switch as `*`, and which side it is; nothing if it has no switch.
std::optional<std::pair<std::string, int>> split(const std::string& name) {
  for (const char* key : {"fast:", "analytic:", "coordinated:"}) {
    const std::size_t at = name.find(key);
    if (at == std::string::npos) continue;
    const std::size_t value = at + std::char_traits<char>::length(key);
    if (value >= name.size() || (name[value] != '0' && name[value] != '1')) continue;
    if (value + 1 < name.size() && name[value + 1] != '/') continue;
    std::string pair = name;
    pair[value] = '*';
    return std::make_pair(pair, name[value] - '0');
  }
  return std::nullopt;
}

using Measures = std::vector<std::pair<std::string, double>>;

// The measures of one run: the summary counters a benchmark reports, or its
// time per iteration (in the benchmark's unit) when it reports none.
Measures measures(const benchmark::BenchmarkReporter::Run& run) {
  Measures out;
  for (const char* key : {"median_ms", "p95_ms", "median_s", "p95_s"}) {
    const auto it = run.counters.find(key);
    if (it != run.counters.end()) out.emplace_back(key, it->second.value);
  }
  if (out.empty()) out.emplace_back("time", run.GetAdjustedRealTime());
  return out;
}

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  // Colour only on a terminal, and the counters as Google Benchmark prints them by default.
  RatioReporter() : ConsoleReporter(isatty(fileno(stdout)) ? OO_Color : OO_None) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.error_occurred || run.run_type != Run::RT_Iteration) continue;
      // The function and its arguments only: not "iterations:1" and the like.
      const std::string name = run.run_name.args.empty() ? run.run_name.function_name
                                                          : run.run_name.function_name + "/" + run.run_name.args;
      const auto key = split(name);
      if (!key) continue;
      if (!pairs_.contains(key->first)) order_.push_back(key->first);
      Pair& pair = pairs_[key->first];
      (key->second == 0 ? pair.before : pair.now) = measures(run);
      pair.unit = benchmark::GetTimeUnitString(run.time_unit);
    }
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    bool header = false;
    for (const std::string& name : order_) {
      const Pair& pair = pairs_[name];
      if (pair.before.empty() || pair.now.empty()) continue;
      if (!header) {
        std::printf("\nBefore (switch 0) and now (switch 1), in this run\n");
        std::printf("%-46s %-12s %12s %12s %7s  %s\n", "benchmark", "measure", "before", "now", "ratio", "target (DESIGN §11)");
        header = true;
      }
      for (std::size_t m = 0; m < pair.before.size() && m < pair.now.size(); ++m) {
        const std::string& measure = pair.before[m].first;
        const double before = pair.before[m].second, now = pair.now[m].second;
        const std::string label = measure == "time" ? "time_" + pair.unit : measure;
        std::string target = "-";
        for (const Target& t : kTargets)
          if (name == t.benchmark && measure == t.measure) {
            char buffer[64];
            std::snprintf(buffer, sizeof buffer, "<= %g: %s", t.bound, now <= t.bound ? "met" : "open");
            target = buffer;
          }
        std::printf("%-46s %-12s %12.4g %12.4g %7.2f  %s\n", name.c_str(), label.c_str(), before, now,
                    now > 0 ? before / now : 0.0, target.c_str());
      }
    }
    std::fflush(stdout);
  }

 private:
  struct Pair {
    Measures before, now;  // switch 0, switch 1
    std::string unit;      // of "time"
  };
  std::map<std::string, Pair> pairs_;  // by name, the switch as `*`
  std::vector<std::string> order_;     // the names, first run first
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
