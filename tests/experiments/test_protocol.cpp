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
// of the draws redrawn as infeasible at every N (DESIGN §4, §14).
TEST(Protocol, DefaultPresetsFrozenSetsAreWhatTheSamplerDraws) {
  const Scene scene = *scene_preset("paper");
  for (int n : {12, 16, 20}) {
    const std::string path = std::string(DUET_SOURCE_DIR) + "/paper_results/instances/instances-n" + std::to_string(n) + ".json";
    const InstanceSet drawn = generate_instances(scene, n, 30, kProtocolSeed);
    EXPECT_EQ(dump_pretty(instances_to_json(drawn)), read_text_file(path)) << path;
    ASSERT_TRUE(drawn.generator.draws.has_value());
    const DrawCounts& d = *drawn.generator.draws;
    EXPECT_LE(10 * d.infeasible, d.total) << path << ": more than 10 % of the draws infeasible";
    EXPECT_EQ(load_instances(path).scene, scene) << path;
  }
}

// The calibrated presets before it, whose files call them "paper": DESIGN
// §14's (now "paper-v2"), the one with the carried-tilt bound ("paper-v3")
// and the one with coordinated shared steps ("paper-v4") draw the same
// instances (none of the keys between them moves the sampler's workspace);
// their sets are paper_results/paper-v{2,3,4}/instances, byte for byte.
TEST(Protocol, EarlierCalibratedPresetsFrozenSetsAreWhatTheSamplerDraws) {
  for (int n : {12, 16, 20}) {
    const std::string name = "/instances/instances-n" + std::to_string(n) + ".json";
    const InstanceSet v2 = generate_instances(*scene_preset("paper-v2"), n, 30, kProtocolSeed);
    for (const char* preset : {"paper-v2", "paper-v3", "paper-v4"}) {
      const std::string path = std::string(DUET_SOURCE_DIR) + "/paper_results/" + preset + name;
      InstanceSet drawn = generate_instances(*scene_preset(preset), n, 30, kProtocolSeed);
      EXPECT_EQ(drawn.instances, v2.instances) << path;
      drawn.scene.name = "paper";
      EXPECT_EQ(dump_pretty(instances_to_json(drawn)), read_text_file(path)) << path;
    }
  }
}

}  // namespace
}  // namespace duet
