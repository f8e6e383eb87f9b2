// Declared parameters (DESIGN §12, §13): strict parsing with one-line
// messages naming the key, the type and the range; JSON with integers and
// booleans as such; the methods' declarations, and SEARCH's node limit.
#include <gtest/gtest.h>

#include <stdexcept>

#include "core/sampler.hpp"
#include "core/tgraph.hpp"
#include "planners/allocation/registry.hpp"
#include "planners/parameters.hpp"

namespace duet {
namespace {

ParameterValues example() {
  return ParameterValues({{"node_limit", ParameterType::integer, 4000, 1, 100000, "a count"},
                          {"range", ParameterType::real, 1.0, 0.0, 10.0, "a length"},
                          {"verbose", ParameterType::boolean, 0, 0, 1, "a switch"}});
}

// The message of the std::invalid_argument that setting key=text throws.
std::string rejection(const std::string& key, const std::string& text) {
  ParameterValues p = example();
  try {
    p.set(key, text);
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(p.to_json(), example().to_json()) << "a rejected value changed the values";
    return e.what();
  }
  ADD_FAILURE() << key << "=" << text << " was accepted";
  return "";
}

TEST(Parameters, DefaultsUnlessSet) {
  ParameterValues p = example();
  EXPECT_EQ(p.integer("node_limit"), 4000);
  EXPECT_EQ(p.real("range"), 1.0);
  EXPECT_FALSE(p.boolean("verbose"));
  p.set("node_limit", "100000");
  p.set("range", "0.5");
  p.set("verbose", "true");
  EXPECT_EQ(p.integer("node_limit"), 100000);
  EXPECT_EQ(p.real("range"), 0.5);
  EXPECT_TRUE(p.boolean("verbose"));
  p.set("range", "1e-3");
  EXPECT_EQ(p.real("range"), 1e-3);
  p.set("range", "10");  // the bounds are inclusive, a real may be written as an integer
  EXPECT_EQ(p.real("range"), 10.0);
  p.set("node_limit", "1");
  EXPECT_EQ(p.integer("node_limit"), 1);
  p.set("verbose", "false");
  EXPECT_FALSE(p.boolean("verbose"));
}

TEST(Parameters, BadValuesAreRejectedWithOneLineNamingKeyTypeAndRange) {
  EXPECT_EQ(rejection("node_limit", "4000.5"), "parameter node_limit: \"4000.5\" is not an integer (integer in [1, 100000])");
  EXPECT_EQ(rejection("node_limit", "4e3"), "parameter node_limit: \"4e3\" is not an integer (integer in [1, 100000])");
  EXPECT_EQ(rejection("node_limit", "0"), "parameter node_limit: \"0\" is out of range (integer in [1, 100000])");
  EXPECT_EQ(rejection("node_limit", "99999999999999999999"),
            "parameter node_limit: \"99999999999999999999\" is out of range (integer in [1, 100000])");
  EXPECT_EQ(rejection("range", "abc"), "parameter range: \"abc\" is not a number (real in [0, 10])");
  EXPECT_EQ(rejection("range", "0.5x"), "parameter range: \"0.5x\" is not a number (real in [0, 10])");
  EXPECT_EQ(rejection("range", "nan"), "parameter range: \"nan\" is not finite (real in [0, 10])");
  EXPECT_EQ(rejection("range", "inf"), "parameter range: \"inf\" is not finite (real in [0, 10])");
  EXPECT_EQ(rejection("range", "-0.1"), "parameter range: \"-0.1\" is out of range (real in [0, 10])");
  EXPECT_EQ(rejection("range", "1e999"), "parameter range: \"1e999\" is out of range (real in [0, 10])");
  EXPECT_EQ(rejection("verbose", "1"), "parameter verbose: \"1\" is not a boolean (boolean (true or false))");
  // No leading or trailing spaces, no empty value, no sign but minus.
  for (const char* text : {" 5", "5 ", "", "+5"}) {
    EXPECT_NE(rejection("node_limit", text).find("is not an integer"), std::string::npos) << '"' << text << '"';
    EXPECT_NE(rejection("range", text).find("is not a number"), std::string::npos) << '"' << text << '"';
  }
}

TEST(Parameters, UnknownKeyListsTheDeclaredKeys) {
  EXPECT_EQ(rejection("nodes", "5"), "unknown parameter \"nodes\" (declared: node_limit, range, verbose)");
  ParameterValues none;
  try {
    none.set("x", "1");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "unknown parameter \"x\" (none are declared)");
  }
}

TEST(Parameters, ReadingAnUndeclaredOrMistypedKeyIsAProgrammingError) {
  const ParameterValues p = example();
  EXPECT_THROW((void)p.real("nodes"), std::logic_error);
  EXPECT_THROW((void)p.real("node_limit"), std::logic_error);
  EXPECT_THROW((void)p.integer("verbose"), std::logic_error);
  EXPECT_THROW(ParameterValues({{"a", ParameterType::real, 2, 0, 1, ""}}), std::logic_error);  // default outside
  EXPECT_THROW(ParameterValues({{"a", ParameterType::integer, 1, 0.5, 2, ""}}), std::logic_error);
  EXPECT_THROW(ParameterValues({{"a", ParameterType::real, 0, 0, 1, ""}, {"a", ParameterType::real, 0, 0, 1, ""}}),
               std::logic_error);
}

TEST(Parameters, TextReadsBackAsTheSameValue) {
  ParameterValues p = example();
  p.set("range", "0.1");
  EXPECT_EQ(p.text("node_limit"), "4000");
  EXPECT_EQ(p.text("range"), "0.1");
  EXPECT_EQ(p.text("verbose"), "false");
  ParameterValues q = example();
  for (const ParameterSpec& s : p.specs()) q.set(s.name, p.text(s.name));
  EXPECT_EQ(q.to_json(), p.to_json());
  EXPECT_THROW((void)p.text("nodes"), std::logic_error);
}

TEST(Parameters, JsonHasIntegersRealsAndBooleans) {
  ParameterValues p = example();
  p.set("range", "0.25");
  const nlohmann::json j = p.to_json();
  EXPECT_EQ(j.dump(), R"({"node_limit":4000,"range":0.25,"verbose":false})");
  EXPECT_TRUE(j["node_limit"].is_number_integer());
  const nlohmann::json specs = p.specs_to_json();
  ASSERT_EQ(specs.size(), 3u);
  EXPECT_EQ(specs[0].dump(),
            R"({"default":4000,"description":"a count","max":100000,"min":1,"name":"node_limit","type":"integer"})");
  EXPECT_EQ(specs[2]["default"], false);
}

TEST(Parameters, EveryMethodDeclaresValidParametersAndSearchItsNodeLimit) {
  for (const AllocatorInfo& info : allocator_registry()) {
    const ParameterValues defaults = allocator_parameters(info);  // throws if a spec is malformed
    EXPECT_NE(info.create(1, defaults), nullptr) << info.name;
  }
  EXPECT_EQ(allocator_parameters(*find_allocator("search")).to_json(), (nlohmann::json{{"node_limit", 4000000}}));
  for (const char* name : {"greedy", "distance", "random"})
    EXPECT_TRUE(find_allocator(name)->parameters.empty()) << name;
}

TEST(Parameters, SearchFailsWithSearchLimitBeyondItsNodeLimit) {
  const Scene scene = *scene_preset("paper");
  const Instance inst = generate_instances(scene, 20, 1, 5).instances.front();
  const Clutter clutter(inst, scene);
  AllocationState state;
  state.clutter = &clutter;
  state.failed.assign(2, ObjectSet{});
  ParameterValues p = ParameterValues(search_parameters());
  const Decision unlimited = make_search(0, p)->decide(state);
  ASSERT_FALSE(unlimited.tasks.empty());
  p.set("node_limit", "3");
  const Decision limited = make_search(0, p)->decide(state);
  EXPECT_TRUE(limited.tasks.empty());
  EXPECT_EQ(limited.failure.kind, Failure::search_limit);
}

}  // namespace
}  // namespace duet
