// Task-level microbenchmarks against DESIGN §11: the T-graph of one robot
// and SEARCH on N = 20 instances of the paper scene.
#include <benchmark/benchmark.h>

#include <map>

#include "core/sampler.hpp"
#include "core/tgraph.hpp"
#include "planners/allocation/registry.hpp"
#include "planners/pipeline/pipeline.hpp"

namespace {

using namespace duet;

const InstanceSet& instances(int n) {
  static std::map<int, InstanceSet> sets;
  auto it = sets.find(n);
  if (it == sets.end()) it = sets.emplace(n, generate_instances(*scene_preset("paper"), n, 30, 7)).first;
  return it->second;
}

// One robot's T-graph in the initial state (build only), cycling over 30 instances.
void BM_TGraphBuild(benchmark::State& state) {
  const InstanceSet& set = instances(static_cast<int>(state.range(0)));
  std::vector<Clutter> clutters;
  for (const Instance& inst : set.instances) clutters.emplace_back(inst, set.scene);
  std::size_t i = 0;
  for (auto _ : state) {
    TGraph graph(clutters[i++ % clutters.size()], 1, ObjectSet{}, ObjectSet{});
    benchmark::DoNotOptimize(graph);
  }
}
BENCHMARK(BM_TGraphBuild)->Arg(12)->Arg(16)->Arg(20)->Unit(benchmark::kMicrosecond);

// The T-graph and the plan O_R^1 (ORP for one robot).
void BM_PlanForRobot(benchmark::State& state) {
  const InstanceSet& set = instances(static_cast<int>(state.range(0)));
  std::vector<Clutter> clutters;
  for (const Instance& inst : set.instances) clutters.emplace_back(inst, set.scene);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(plan_for_robot(clutters[i++ % clutters.size()], 1, {}, {}));
}
BENCHMARK(BM_PlanForRobot)->Arg(20)->Unit(benchmark::kMicrosecond);

// SEARCH from the initial state: plans of both robots plus the uniform-cost search.
void BM_Search(benchmark::State& state) {
  const InstanceSet& set = instances(static_cast<int>(state.range(0)));
  std::vector<Clutter> clutters;
  for (const Instance& inst : set.instances) clutters.emplace_back(inst, set.scene);
  std::size_t i = 0;
  for (auto _ : state) {
    AllocationState s;
    s.clutter = &clutters[i++ % clutters.size()];
    s.failed.assign(2, ObjectSet{});
    auto search = make_search(0, ParameterValues(search_parameters()));
    benchmark::DoNotOptimize(search->decide(s));
  }
}
BENCHMARK(BM_Search)->Arg(12)->Arg(16)->Arg(20)->Unit(benchmark::kMicrosecond);

// A whole task-level run (ORP, MMTA, MMAS) per method.
void BM_TaskLevelRun(benchmark::State& state, const char* method) {
  const InstanceSet& set = instances(20);
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(run_pipeline(set.scene, set.instances[i++ % set.instances.size()], method));
}
BENCHMARK_CAPTURE(BM_TaskLevelRun, search, "search")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_TaskLevelRun, greedy, "greedy")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_TaskLevelRun, distance, "distance")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_TaskLevelRun, random, "random")->Unit(benchmark::kMicrosecond);

}  // namespace

