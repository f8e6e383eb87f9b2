// How a sweep's runs are dealt to shards (docs/slurm.md): the slices are disjoint
// and cover the sweep, their counts differ by at most one, and with as many
// shards as methods every shard holds every method, each as often as the
// instance count allows (a plain round robin gave shard 0 every SEARCH run).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>

#include "experiments/sweep_plan.hpp"

namespace duet {
namespace {

SweepPlan plan(int instances, int methods, int shards) {
  SweepPlan p;
  // (appended piecewise: GCC 12's -Wrestrict misfires on "i" + std::string)
  for (int i = 0; i < instances; ++i) p.instances.push_back(std::string("i").append(std::to_string(i)));
  for (int m = 0; m < methods; ++m) p.methods.push_back(std::string("m").append(std::to_string(m)));
  p.shard.count = shards;
  return p;
}

TEST(SweepPlan, ShardsAreDisjointCoverTheSweepAndDifferByAtMostOneRun) {
  for (int instances : {1, 2, 7, 30})
    for (int methods : {1, 2, 4, 6})
      for (int shards : {1, 2, 3, 4, 5, 8}) {
        SCOPED_TRACE(testing::Message() << instances << " instances, " << methods << " methods, " << shards << " shards");
        SweepPlan p = plan(instances, methods, shards);
        std::set<std::size_t> seen;
        std::size_t least = p.size(), most = 0;
        for (int k = 0; k < shards; ++k) {
          p.shard.index = k;
          const std::vector<std::size_t> slice = p.slice();
          EXPECT_TRUE(std::is_sorted(slice.begin(), slice.end()));
          for (std::size_t i : slice) EXPECT_TRUE(seen.insert(i).second) << "run " << i << " in two shards";
          least = std::min(least, slice.size());
          most = std::max(most, slice.size());
        }
        EXPECT_EQ(seen.size(), p.size());
        EXPECT_LE(most - least, 1u);
      }
}

TEST(SweepPlan, WithAsManyShardsAsMethodsEveryShardHoldsEveryMethod) {
  for (int methods : {2, 4, 6}) {
    const int instances = 30;
    SweepPlan p = plan(instances, methods, methods);
    for (int k = 0; k < methods; ++k) {
      p.shard.index = k;
      std::map<std::size_t, int> per_method;
      std::set<std::size_t> instances_held;
      for (std::size_t i : p.slice()) {
        ++per_method[p.method_of(i)];
        instances_held.insert(p.instance_of(i));
      }
      ASSERT_EQ(per_method.size(), static_cast<std::size_t>(methods)) << "shard " << k;
      for (const auto& [m, count] : per_method) {
        EXPECT_GE(count, instances / methods) << "shard " << k << ", method " << m;
        EXPECT_LE(count, instances / methods + 1) << "shard " << k << ", method " << m;
      }
      EXPECT_EQ(instances_held.size(), static_cast<std::size_t>(instances)) << "shard " << k;  // one run of each
    }
  }
}

}  // namespace
}  // namespace duet
