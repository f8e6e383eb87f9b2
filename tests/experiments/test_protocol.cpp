// The frozen protocol (DESIGN §10).  The first preset's sets,
// committed in paper_results/paper-v1/instances before the preset was kept
// as "paper-v1" (DESIGN §14), are what the sampler still draws for it and seed
// 2022: the same instances, object for object, and the same scene but for
// its name and the keys added since (target_region, the draw counts), which
// load as the first version's values.  If this fails, the sampler or the
// preset changed, and every published number of the first reproduction with it.
#include <gtest/gtest.h>

#include "core/json_io.hpp"
#include "core/sampler.hpp"
#include "experiments/reproduce.hpp"

namespace duet {
namespace {

TEST(Protocol, FirstPresetsFrozenSetsAreWhatTheSamplerDraws) {
  const Scene scene = *scene_preset("paper-v1");
  for (int n : {12, 16, 20}) {
    const std::string path =
        std::string(DUET_SOURCE_DIR) + "/paper_results/paper-v1/instances/instances-n" + std::to_string(n) + ".json";
    const InstanceSet frozen = load_instances(path);
    const InstanceSet drawn = generate_instances(scene, n, 30, kProtocolSeed);
    EXPECT_EQ(frozen.instances, drawn.instances) << path;
    EXPECT_EQ(frozen.generator.seed, drawn.generator.seed) << path;
    EXPECT_FALSE(frozen.generator.draws.has_value()) << path;
    Scene renamed = frozen.scene;
    EXPECT_EQ(renamed.name, "paper");
    renamed.name = "paper-v1";
    EXPECT_EQ(renamed, scene) << path;
    // Its bytes are the first version's writer: every key but the new ones.
    nlohmann::json now = instances_to_json(drawn);
    now["scene"]["name"] = "paper";
    now["scene"].erase("target_region");
    now["generator"].erase("draws");
    EXPECT_EQ(dump_pretty(now), read_text_file(path)) << path;
  }
}

// The default preset's protocol sets (paper_results/instances): what the
// sampler draws for "paper" and seed 2022, byte for byte, with at most 10 %
// of the draws redrawn as infeasible at every N (DESIGN §4, §14).  The
// calibrated preset before the carried-tilt bound (DESIGN §14's, now
// "paper-v2") drew the same instances; its sets, which its files call
// "paper", are paper_results/paper-v2/instances, byte for byte; so are the
// sets of the preset before coordinated shared steps ("paper-v3", which its
// files call "paper"), paper_results/paper-v3/instances.
TEST(Protocol, CalibratedPresetsFrozenSetsAreWhatTheSamplerDraws) {
  const Scene scene = *scene_preset("paper"), before = *scene_preset("paper-v2"), v3 = *scene_preset("paper-v3");
  for (int n : {12, 16, 20}) {
    const std::string name = "/instances-n" + std::to_string(n) + ".json";
    const std::string path = std::string(DUET_SOURCE_DIR) + "/paper_results/instances" + name;
    const std::string path_v2 = std::string(DUET_SOURCE_DIR) + "/paper_results/paper-v2/instances" + name;
    const InstanceSet drawn = generate_instances(scene, n, 30, kProtocolSeed);
    EXPECT_EQ(dump_pretty(instances_to_json(drawn)), read_text_file(path)) << path;
    ASSERT_TRUE(drawn.generator.draws.has_value());
    const DrawCounts& d = *drawn.generator.draws;
    EXPECT_LE(10 * d.infeasible, d.total) << path << ": more than 10 % of the draws infeasible";
    EXPECT_EQ(load_instances(path).scene, scene) << path;
    InstanceSet drawn_v2 = generate_instances(before, n, 30, kProtocolSeed);
    EXPECT_EQ(drawn_v2.instances, drawn.instances) << path_v2;
    drawn_v2.scene.name = "paper";
    EXPECT_EQ(dump_pretty(instances_to_json(drawn_v2)), read_text_file(path_v2)) << path_v2;
    const std::string path_v3 = std::string(DUET_SOURCE_DIR) + "/paper_results/paper-v3/instances" + name;
    InstanceSet drawn_v3 = generate_instances(v3, n, 30, kProtocolSeed);
    EXPECT_EQ(drawn_v3.instances, drawn.instances) << path_v3;
    drawn_v3.scene.name = "paper";
    EXPECT_EQ(dump_pretty(instances_to_json(drawn_v3)), read_text_file(path_v3)) << path_v3;
  }
}

}  // namespace
}  // namespace duet
