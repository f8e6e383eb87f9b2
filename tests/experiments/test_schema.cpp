// One results schema (docs/formats.md): the writer, the typed reader and the Python
// reader's copy (analysis/duet_analysis/schema.json) agree, and every name
// table round-trips.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "core/json_io.hpp"
#include "core/sampler.hpp"
#include "experiments/results_file.hpp"
#include "planners/pipeline/pipeline.hpp"

namespace duet {
namespace {

using nlohmann::json;

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines_of(const std::string& path) {
  std::vector<std::string> lines;
  std::istringstream in(slurp(path));
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

const std::string kFixtures = std::string(DUET_SOURCE_DIR) + "/analysis/tests/fixtures/";

TEST(Schema, PythonCopyIsTheWritersSchema) {
  EXPECT_EQ(slurp(std::string(DUET_SOURCE_DIR) + "/analysis/duet_analysis/schema.json"), dump_pretty(results_schema()))
      << "regenerate it: duet schema > analysis/duet_analysis/schema.json";
}

// The fixtures the Python schema test reads were written by this side: the
// typed mapping reads them and writes the same records and header back.
TEST(Schema, FixturesRoundTripThroughTheTypedValues) {
  for (const char* name : {"schema-motion-n16.jsonl", "schema-task-n16.jsonl"}) {
    const std::string path = kFixtures + name;
    const std::vector<std::string> lines = lines_of(path);
    ASSERT_GT(lines.size(), 1u) << path;
    const json top = json::parse(lines[0]);
    EXPECT_EQ(results_header_to_json(results_header_from_json(JsonCursor(top["header"], path, "/header"))), top["header"]);
    for (std::size_t i = 1; i < lines.size(); ++i) {
      const json record = json::parse(lines[i]);
      EXPECT_EQ(run_record_to_json(run_record_from_json(JsonCursor(record, path, ""))), record) << path << ":" << i + 1;
    }
    const ResultsFile file = read_results_file(path);
    EXPECT_EQ(file.runs.size(), lines.size() - 1);
  }
}

std::set<std::string> keys_when(std::initializer_list<const char*> whens) {
  std::set<std::string> keys;
  for (const json& k : run_record_keys())
    for (const char* w : whens)
      if (k[1] == w) keys.insert(k[0].get<std::string>());
  return keys;
}

std::set<std::string> keys_of(const json& record) {
  std::set<std::string> keys;
  for (auto it = record.begin(); it != record.end(); ++it) keys.insert(it.key());
  return keys;
}

// Fresh records, with a replan and without: exactly the schema's keys.
TEST(Schema, RecordsCarryExactlyTheSchemasKeys) {
  const Scene scene = *scene_preset("paper");
  const InstanceSet set = generate_instances(scene, 12, 6, 5);
  RunOptions options;
  EXPECT_EQ(keys_of(run_record_to_json(run_pipeline(scene, set.instances[0], "greedy", options))), keys_when({"always"}));
  options.motion = MotionMode::planned;
  options.feasible = [](const Task&, int attempt) { return attempt != 0; };  // the first pick is refused once
  RunRecord r;
  for (const Instance& inst : set.instances) {  // the first that succeeds around the refusal
    r = run_pipeline(scene, inst, "greedy", options);
    if (r.success) break;
  }
  ASSERT_TRUE(r.success) << r.failure;
  ASSERT_EQ(r.replan_log.size(), 1u);
  EXPECT_EQ(r.replan_log[0].cause, ReplanCause::injected);
  const json j = run_record_to_json(r);
  EXPECT_EQ(keys_of(j), keys_when({"always", "motion", "makespan", "coordinated"}));
  EXPECT_EQ(j["replan_causes"], json({{"injected", 1}}));
  EXPECT_EQ(run_record_to_json(run_record_from_json(JsonCursor(j, "fresh", ""))), j);
  // The scene before coordinated shared steps: no step_arms.
  const Scene composite = *scene_preset("paper-v3");
  RunRecord c;
  for (const Instance& inst : set.instances) {
    c = run_pipeline(composite, inst, "greedy", options);
    if (c.success) break;
  }
  ASSERT_TRUE(c.success) << c.failure;
  EXPECT_EQ(keys_of(run_record_to_json(c)), keys_when({"always", "motion", "makespan"}));
}

TEST(Names, EveryNameRoundTrips) {
  for (Failure f : all_failures()) {
    const RunFailure failure{f, f == Failure::none ? "" : " for robot 2 in step 7"};
    EXPECT_EQ(parse_failure(failure_text(failure)), failure) << failure_text(failure);
  }
  EXPECT_EQ(parse_failure("internal error: boom")->kind, Failure::internal_error);
  EXPECT_FALSE(parse_failure("exploded"));
  for (ReplanCause c : all_replan_causes()) EXPECT_EQ(parse_replan_cause(replan_cause_name(c)), c);
  for (Blocker b : all_blockers()) EXPECT_EQ(parse_blocker(blocker_name(b)), b);
  EXPECT_FALSE(parse_replan_cause("ik"));
  std::set<std::string_view> statuses;
  for (MotionStatus m : all_motion_statuses()) statuses.insert(motion_status_name(m));
  EXPECT_EQ(statuses.size(), all_motion_statuses().size());
  EXPECT_EQ(motion_mode(kTaskLevel), MotionMode::none);
  EXPECT_EQ(motion_mode("rrtconnect"), MotionMode::planned);
}

TEST(Schema, ReaderRefusesWhatTheWriterNeverWrites) {
  const Scene scene = *scene_preset("paper");
  const InstanceSet set = generate_instances(scene, 12, 1, 5);
  const json good = run_record_to_json(run_pipeline(scene, set.instances[0], "search"));
  const auto refused = [](json j, const std::string& pointer) {
    try {
      run_record_from_json(JsonCursor(j, "f.jsonl", "/line/2"));
    } catch (const InputError& e) {
      EXPECT_EQ(e.pointer(), pointer) << e.what();
      return;
    }
    ADD_FAILURE() << "accepted " << j.dump();
  };
  json j = good;
  j["colour"] = "red";
  refused(j, "/line/2/colour");
  j = good;
  j["failure"] = "exploded";
  refused(j, "/line/2/failure");
  j = good;
  j["switches"] = 99;
  refused(j, "/line/2/switches");
  j = good;
  j["sequence"][0]["object"] = 12;
  refused(j, "/line/2/sequence/0/object");
}

}  // namespace
}  // namespace duet
