// The sampler (DESIGN §4): same arguments, same bytes; instance i does not
// depend on the count; no overlaps; every instance non-trivial and feasible.
#include <gtest/gtest.h>

#include "core/json_io.hpp"
#include "core/random.hpp"
#include "core/sampler.hpp"
#include "core/tgraph.hpp"

namespace duet {
namespace {

const Scene& paper() {
  static const Scene scene = *scene_preset("paper-v1");
  return scene;
}

TEST(Sampler, SameArgumentsSameBytes) {
  const std::string a = dump_pretty(instances_to_json(generate_instances(paper(), 20, 10, 5)));
  const std::string b = dump_pretty(instances_to_json(generate_instances(paper(), 20, 10, 5)));
  EXPECT_EQ(a, b);
  const std::string c = dump_pretty(instances_to_json(generate_instances(paper(), 20, 10, 6)));
  EXPECT_NE(a, c);
}

TEST(Sampler, InstanceIDoesNotDependOnTheCount) {
  const InstanceSet few = generate_instances(paper(), 16, 3, 11);
  const InstanceSet many = generate_instances(paper(), 16, 12, 11);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(few.instances[static_cast<std::size_t>(i)], many.instances[static_cast<std::size_t>(i)]);
  EXPECT_EQ(many.instances[7], draw_instance(paper(), 16, 11, 7));
}

TEST(Sampler, PinnedFirstInstance) {
  // Pins the portable stream end to end: if this changes, every published
  // instance set changes.  Update only with a format version bump or a
  // change of the paper preset (the r_g calibration, paper_results/paper-v1/calibration).
  const Instance inst = draw_instance(paper(), 12, 1, 0);
  EXPECT_EQ(inst.id, "n12-s1-0000");
  EXPECT_EQ(inst.seed, instance_stream_seed(1, 12, 0));
  EXPECT_EQ(hash_name(instance_to_json(inst).dump()), 6570230513590344944ULL) << instance_to_json(inst).dump();
}

class SamplerProperties : public ::testing::TestWithParam<int> {};

TEST_P(SamplerProperties, ValidNonTrivialFeasible) {
  const int n = GetParam();
  const InstanceSet set = generate_instances(paper(), n, 60, 2022);
  for (const Instance& inst : set.instances) {
    ASSERT_EQ(inst.object_count(), n);
    for (const Object& o : inst.objects) {
      EXPECT_TRUE(inside_shelf(paper().shelf, o.centre(), o.r)) << inst.id;
      EXPECT_GE(o.r, paper().objects.radius_min);
      EXPECT_LE(o.r, paper().objects.radius_max);
      EXPECT_GE(o.h, paper().objects.height_min);
      EXPECT_LE(o.h, paper().objects.height_max);
      for (const Object& p : inst.objects)
        if (p.id < o.id) {
          const double gap = o.r + p.r + paper().objects.gap;
          EXPECT_GE(squared_distance(o.centre(), p.centre()), gap * gap) << inst.id << " " << o.id << "/" << p.id;
        }
    }
    // The target lies in both robots' workspaces.
    for (int robot = 1; robot <= 2; ++robot)
      EXPECT_TRUE(in_workspace(paper(), robot, inst.objects[static_cast<std::size_t>(inst.target)].centre()));
    // Non-trivial: no robot reaches the target directly; feasible: some robot has a plan.
    const Clutter clutter(inst, paper());
    bool any = false;
    for (int robot = 1; robot <= 2; ++robot) {
      EXPECT_FALSE(clutter.can_access(robot, inst.target, {}, {})) << inst.id;
      any = any || plan_for_robot(clutter, robot, {}, {}).has_value();
    }
    EXPECT_TRUE(any) << inst.id;
    EXPECT_EQ(instance_defect(paper(), inst), "");
  }
}

INSTANTIATE_TEST_SUITE_P(ObjectCounts, SamplerProperties, ::testing::Values(6, 12, 16, 20, 30));

TEST(Sampler, RoundTripsThroughJson) {
  const InstanceSet set = generate_instances(paper(), 12, 5, 3);
  const nlohmann::json j = instances_to_json(set);
  const InstanceSet back = instances_from_json(JsonCursor(j, "memory"));
  EXPECT_EQ(back, set);
  EXPECT_EQ(dump_pretty(instances_to_json(back)), dump_pretty(j));
}

// The target region (DESIGN §3) bounds where the target is drawn, not the
// other objects.
TEST(Sampler, TargetRegionBoundsTheTargetOnly) {
  Scene deep = paper();
  deep.target_region = TargetRegion{0.35, 0.5};
  int others_in_front = 0;
  for (const Instance& inst : generate_instances(deep, 16, 40, 21).instances) {
    const Object& t = inst.objects[static_cast<std::size_t>(inst.target)];
    EXPECT_GE(t.y, 0.35) << inst.id;
    for (int robot : {1, 2}) EXPECT_TRUE(in_workspace(deep, robot, t.centre())) << inst.id;
    for (const Object& o : inst.objects) others_in_front += o.y < 0.35 ? 1 : 0;
  }
  EXPECT_GT(others_in_front, 0);
  // The same streams with the whole shelf give other targets.
  EXPECT_NE(generate_instances(deep, 16, 10, 21).instances, generate_instances(paper(), 16, 10, 21).instances);
}

// Every draw is counted once, as what it became; a set's counts are the sum
// of its instances'.
TEST(Sampler, DrawCountsAddUpAndFollowTheScene) {
  const InstanceSet set = generate_instances(paper(), 20, 25, 17);
  ASSERT_TRUE(set.generator.draws.has_value());
  const DrawCounts& d = *set.generator.draws;
  EXPECT_EQ(d.accepted, 25);
  EXPECT_EQ(d.total, d.accepted + d.infeasible + d.trivial + d.no_target + d.unplaced);
  DrawCounts sum;
  for (int i = 0; i < 25; ++i) draw_instance(paper(), 20, 17, i, &sum);
  EXPECT_EQ(sum, d);
  // At N = 20 with the disc rule most redraws are infeasible (DESIGN §4).
  EXPECT_GT(d.infeasible, d.trivial);
  // A thin band at the back of the shelf holds a target in few draws.
  Scene thin = paper();
  thin.target_region = TargetRegion{0.44, 0.46};
  const DrawCounts t = *generate_instances(thin, 12, 10, 17).generator.draws;
  EXPECT_GT(t.fraction(t.no_target), 0.5);
  EXPECT_NE(describe_draws(t).find("without a target"), std::string::npos);
}

TEST(Sampler, ImpossibleRequestsFailCleanly) {
  EXPECT_THROW(generate_instances(paper(), 120, 1, 1), SamplingError);
}

}  // namespace
}  // namespace duet
