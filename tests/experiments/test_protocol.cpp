// The frozen protocol (issue 5, DESIGN §10): the instance sets committed in
// paper_results/instances are what the sampler draws for the paper preset and
// seed 2022, byte for byte.  If this fails, the sampler, the preset or the
// file format changed, and every published number with it.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/json_io.hpp"
#include "core/sampler.hpp"
#include "experiments/reproduce.hpp"

namespace duet {
namespace {

TEST(Protocol, FrozenInstanceSetsAreWhatTheSamplerDraws) {
  const Scene scene = *scene_preset("paper");
  for (int n : {12, 16, 20}) {
    const std::string path = std::string(DUET_SOURCE_DIR) + "/paper_results/instances/instances-n" + std::to_string(n) + ".json";
    std::ifstream in(path, std::ios::binary);
    ASSERT_TRUE(in) << path;
    std::stringstream frozen;
    frozen << in.rdbuf();
    EXPECT_EQ(dump_pretty(instances_to_json(generate_instances(scene, n, 30, kProtocolSeed))), frozen.str()) << path;
    // And the file loads as a valid instance set of the paper scene.
    const InstanceSet set = load_instances(path);
    EXPECT_EQ(set.instances.size(), 30u);
    EXPECT_EQ(set.scene, scene);
  }
}

}  // namespace
}  // namespace duet
