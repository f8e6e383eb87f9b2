// JSON validation (DESIGN §12): each problem is reported with the file and
// the JSON pointer of the offending value.
#include <gtest/gtest.h>

#include "core/json_io.hpp"
#include "core/sampler.hpp"

namespace duet {
namespace {

using nlohmann::json;

json valid_file() { return instances_to_json(generate_instances(*scene_preset("paper"), 12, 2, 1)); }

// Expects instances_from_json to fail at `pointer` with a message containing `words`.
void expect_error(const json& doc, const std::string& pointer, const std::string& words) {
  try {
    instances_from_json(JsonCursor(doc, "f.json"));
    ADD_FAILURE() << "accepted; expected an error at " << pointer;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "f.json");
    EXPECT_EQ(e.pointer(), pointer) << e.what();
    EXPECT_NE(e.message().find(words), std::string::npos) << e.what();
  }
}

TEST(JsonIo, ValidFileLoads) { EXPECT_NO_THROW(instances_from_json(JsonCursor(valid_file(), "f.json"))); }

TEST(JsonIo, MissingKeys) {
  json doc = valid_file();
  doc["instances"][1]["objects"][3].erase("r");
  expect_error(doc, "/instances/1/objects/3", "missing key \"r\"");
  doc = valid_file();
  doc.erase("scene");
  expect_error(doc, "", "missing key \"scene\"");
  doc = valid_file();
  doc["scene"]["tgraph"].erase("gripper_radius");
  expect_error(doc, "/scene/tgraph", "missing key \"gripper_radius\"");
}

TEST(JsonIo, WrongTypes) {
  json doc = valid_file();
  doc["instances"][0]["objects"][0]["x"] = "0.1";
  expect_error(doc, "/instances/0/objects/0/x", "expected a number, found string");
  doc = valid_file();
  doc["instances"][0]["target"] = 1.5;
  expect_error(doc, "/instances/0/target", "expected an integer");
  doc = valid_file();
  doc["instances"] = json::object();
  expect_error(doc, "/instances", "expected an array");
}

TEST(JsonIo, BadGeometry) {
  json doc = valid_file();
  doc["instances"][0]["objects"][2]["r"] = -0.03;
  expect_error(doc, "/instances/0/objects/2/r", "positive");
  doc = valid_file();
  doc["instances"][0]["objects"][2]["x"] = 0.9;
  expect_error(doc, "/instances/0/objects/2", "not inside the shelf");
  doc = valid_file();
  doc["instances"][0]["objects"][5]["x"] = doc["instances"][0]["objects"][4]["x"];
  doc["instances"][0]["objects"][5]["y"] = doc["instances"][0]["objects"][4]["y"];
  expect_error(doc, "/instances/0/objects/5", "overlaps object 4");
  doc = valid_file();
  doc["instances"][0]["target"] = 12;
  expect_error(doc, "/instances/0/target", "[0, 11]");
  doc = valid_file();
  doc["scene"]["shelf"]["width"] = 0;
  expect_error(doc, "/scene/shelf/width", "positive");
}

TEST(JsonIo, WrongFormatAndIds) {
  json doc = valid_file();
  doc["format"] = "duet.instances/9";
  expect_error(doc, "/format", "duet.instances/1");
  doc = valid_file();
  doc["instances"][1]["id"] = doc["instances"][0]["id"];
  expect_error(doc, "/instances/1/id", "duplicate");
  doc = valid_file();
  doc["instances"][0]["objects"][1]["id"] = 7;
  expect_error(doc, "/instances/0/objects/1/id", "0..N-1");
}

TEST(JsonIo, PointerEscapesKeys) {
  json doc = json::object({{"a/b", json::object()}});
  try {
    JsonCursor(doc, "f").at("a/b").at("c");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), "/a~1b");
  }
}

TEST(JsonIo, SceneRoundTrip) {
  const Scene scene = *scene_preset("paper");
  const json j = scene_to_json(scene);
  EXPECT_EQ(scene_from_json(JsonCursor(j, "s")), scene);
}

}  // namespace
}  // namespace duet
