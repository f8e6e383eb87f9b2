// The duet tool as a user runs it (DESIGN §10, §12): bad input gets one line,
// exit status 2 and no output file; --resume after a kill and any number of
// workers give the same records as one uninterrupted run.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "core/json_io.hpp"
#include "core/sampler.hpp"
#include "experiments/view_assets.hpp"
#include "planners/pipeline/run_record.hpp"
#include "tests/experiments/cli_fixture.hpp"
#include "tests/physical_scene.hpp"

namespace duet {
namespace {

using namespace cli_test;

TEST_F(Cli, GenerateWritesTheDesignKeys) {
  generate("i.json", 12, 3);
  const json j = json::parse(slurp(path("i.json")));
  EXPECT_EQ(j["format"], "duet.instances/1");
  EXPECT_EQ(j["scene"]["robots"][0]["id"], 1);
  EXPECT_TRUE(j["scene"]["robots"][1]["node"].is_array());
  // The default preset's rule is `hand` (paper_results/calibration), with its parameters.
  EXPECT_EQ(j["scene"]["tgraph"]["rule"], "hand");
  for (const char* key : {"hand_half_width", "standoff", "finger_thickness", "finger_clearance", "margin"})
    EXPECT_TRUE(j["scene"]["tgraph"][key].is_number()) << key;
  EXPECT_EQ(j["generator"]["seed"], 1);
  EXPECT_EQ(j["generator"]["objects"], 12);
  EXPECT_EQ(j["generator"]["count"], 3);
  // The draws the set was selected from (DESIGN §4): every draw counted once.
  const json& d = j["generator"]["draws"];
  EXPECT_EQ(d["accepted"], 3);
  EXPECT_EQ(d["total"].get<int>(), d["accepted"].get<int>() + d["infeasible"].get<int>() + d["trivial"].get<int>() +
                                       d["no_target"].get<int>() + d["unplaced"].get<int>());
  EXPECT_DOUBLE_EQ(d["infeasible_fraction"].get<double>(), d["infeasible"].get<double>() / d["total"].get<double>());
  EXPECT_TRUE(j["scene"]["target_region"]["y_min"].is_number());
  ASSERT_EQ(j["instances"].size(), 3u);
  for (const char* key : {"id", "seed", "target", "objects"}) EXPECT_TRUE(j["instances"][0].contains(key)) << key;
  for (const char* key : {"id", "x", "y", "r", "h"}) EXPECT_TRUE(j["instances"][0]["objects"][0].contains(key)) << key;
}

// M = 3 from the command line: the three-arm preset generates, runs every
// method at task level and with motion (trajectories with 3 x 7 joints), and
// the runs name all three robots.
TEST_F(Cli, ThreeArmSceneRunsAtTaskLevelAndWithMotion) {
  ASSERT_EQ(duet("generate --scene three --objects 12 --count 2 --seed 909 --out i3.json").status, 0);
  EXPECT_EQ(json::parse(slurp(path("i3.json")))["scene"]["robots"].size(), 3u);
  const Result task = duet("run --instances i3.json --motion none --no-progress --out t3.jsonl");
  ASSERT_EQ(task.status, 0) << task.err;
  const Result motion = duet("run --instances i3.json --no-progress --workers 2 --trajectories traj3 --out m3.jsonl");
  ASSERT_EQ(motion.status, 0) << motion.err;
  for (const char* file : {"t3.jsonl", "m3.jsonl"}) {
    const std::vector<std::string> lines = comparable(file);
    ASSERT_EQ(lines.size(), 1u + 2 * 4) << file;
    EXPECT_EQ(json::parse(lines[0])["header"]["scene"]["robots"].size(), 3u);
  }
  std::set<int> robots;
  int successes = 0;
  for (const std::string& line : comparable("m3.jsonl")) {
    const json r = json::parse(line);
    if (!r.contains("sequence")) continue;
    successes += r["success"].get<bool>();
    for (const json& t : r["sequence"]) robots.insert(t["robot"].get<int>());
  }
  EXPECT_GT(successes, 0);
  EXPECT_TRUE(robots.count(3) || robots.count(1)) << "an outer robot acts";
  int files = 0;
  for (const auto& entry : fs::directory_iterator(path("traj3"))) {
    const json t = json::parse(slurp(entry.path().string()));
    ++files;
    EXPECT_EQ(t["sample"], "[t (s, from the step's start), robot 1 q1..q7, robot 2 q1..q7, robot 3 q1..q7], at most 10 ms apart");
    for (const json& step : t["steps"]) EXPECT_EQ(step["samples"][0].size(), 22u);
  }
  EXPECT_EQ(files, 8);
}

// Declared parameters from the command line: --param sets one,
// the header records every parameter in force and the libraries' versions,
// --planner selects another motion planner; bad assignments are one line.
TEST_F(Cli, ParamSetsADeclaredParameterAndTheHeaderShowsIt) {
  generate("i.json", 12, 2);
  const Result limited = duet("run --instances i.json --motion none --param search.node_limit=3 --no-progress --out p.jsonl");
  ASSERT_EQ(limited.status, 0) << limited.err;
  const std::vector<std::string> lines = comparable("p.jsonl");
  const json header = json::parse(lines[0])["header"];
  EXPECT_EQ(header["methods"][0]["parameters"], json({{"node_limit", 3}}));
  EXPECT_EQ(header["methods"][1]["parameters"], json::object());
  for (const char* lib : {"ompl", "fcl", "ceres", "eigen", "cgal", "nlohmann_json", "cli11"})
    EXPECT_TRUE(header["libraries"][lib].is_string()) << lib;
  int search_limited = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const json r = json::parse(lines[i]);
    if (r["method"] == "search") search_limited += r["failure"] == "search limit";
  }
  EXPECT_EQ(search_limited, 2);  // three nodes cannot reach any target

  const Result other = duet("run --instances i.json --planner kpiece1 --param kpiece1.goal_bias=0.1 --methods greedy "
                            "--no-progress --out k.jsonl");
  ASSERT_EQ(other.status, 0) << other.err;
  const json k = json::parse(comparable("k.jsonl")[0])["header"]["parameters"];
  EXPECT_EQ(k["motion"], "kpiece1");
  EXPECT_EQ(k["planner"]["name"], "kpiece1");
  EXPECT_EQ(k["planner"]["parameters"]["goal_bias"], 0.1);
  EXPECT_EQ(k["planner"]["parameters"]["max_iterations"], 20000);

  expect_bad("run --instances i.json --param search.nope=1 --out out.jsonl", "--param: (document): search.nope=1: unknown parameter \"nope\"");
  expect_bad("run --instances i.json --param search.node_limit=1.5 --out out.jsonl", "is not an integer");
  expect_bad("run --instances i.json --param search.node_limit=0 --out out.jsonl", "node_limit");
  expect_bad("run --instances i.json --param mine.x=1 --out out.jsonl", "\"mine\" is neither a method");
  expect_bad("run --instances i.json --motion none --param rrtconnect.range=1 --out out.jsonl", "is not the run's");
  expect_bad("run --instances i.json --planner bitrrt --motion rrtconnect --out out.jsonl", "contradicts --motion");
  expect_bad("run --instances i.json --motion prm --out out.jsonl", "unknown motion planner \"prm\"");
}

TEST_F(Cli, RunWritesTheDesignKeys) {
  generate("i.json", 12, 2);
  ASSERT_EQ(duet("run --instances i.json --motion none --out r.jsonl").status, 0);
  std::istringstream in(slurp(path("r.jsonl")));
  std::string line;
  std::getline(in, line);
  const json header = json::parse(line);
  EXPECT_EQ(header["format"], "duet.results/1");
  for (const char* key : {"scene", "parameters", "seeds", "commit", "compiler", "libraries", "methods", "host", "date"})
    EXPECT_TRUE(header["header"].contains(key)) << key;
  int runs = 0;
  while (std::getline(in, line)) {
    const json r = json::parse(line);
    for (const char* key : {"instance", "objects", "method", "success", "sequence", "switches", "switching_rate",
                            "relocated", "replans", "steps", "tamp_time_s", "tamp_time_per_task_s", "failure"})
      EXPECT_TRUE(r.contains(key)) << key;
    ++runs;
  }
  EXPECT_EQ(runs, 8);  // 2 instances x 4 methods
  // Canonical order: instances in file order, methods in the order given.
  ASSERT_EQ(duet("run --instances i.json --motion none --methods random,search,distance --workers 2 --out o.jsonl").status, 0);
  const json set = json::parse(slurp(path("i.json")));
  std::vector<std::string> want, got;
  for (const json& inst : set["instances"])
    for (const char* m : {"random", "search", "distance"}) want.push_back(inst["id"].get<std::string>() + " " + m);
  std::istringstream order(slurp(path("o.jsonl")));
  std::getline(order, line);
  while (std::getline(order, line)) {
    const json r = json::parse(line);
    got.push_back(r["instance"].get<std::string>() + " " + r["method"].get<std::string>());
  }
  EXPECT_EQ(got, want);
}

TEST_F(Cli, BadFlags) {
  generate("i.json", 12, 2);
  expect_bad("frobnicate", "frobnicate");
  expect_bad("run --instances i.json --motion none", "--out");
  expect_bad("run --instances i.json --motion none --methods search,bogus --out out.jsonl", "unknown method \"bogus\"");
  expect_bad("run --instances i.json --motion none --methods '' --out out.jsonl", "no method");
  expect_bad("run --instances i.json --motion warp --out out.jsonl", "--motion");
  expect_bad("run --instances i.json --motion none --workers 0 --out out.jsonl", "--workers");
  expect_bad("run --instances i.json --motion none --workers two --out out.jsonl", "--workers");
  expect_bad("run --instances i.json --motion none --bogus --out out.jsonl", "--bogus");
  expect_bad("generate --scene nowhere --objects 12 --count 2 --seed 1 --out out.jsonl", "unknown scene");
  expect_bad("generate --objects abc --count 2 --seed 1 --out out.jsonl", "--objects");
  expect_bad("generate --objects 1 --count 2 --seed 1 --out out.jsonl", "--objects");
  expect_bad("generate --objects 12 --count 0 --seed 1 --out out.jsonl", "--count");
  expect_bad("generate --objects 12 --count 2 --seed -4 --out out.jsonl", "--seed");
  expect_bad("generate --objects 110 --count 1 --seed 1 --out out.jsonl", "could not draw");
  expect_bad("show --instances i.json --method bogus --out out.jsonl", "unknown method");
  expect_bad("show --instances i.json --instance 99 --out out.jsonl", "no instance");
  expect_bad("run --instances missing.json --motion none --out out.jsonl", "missing.json");
  expect_bad("run --instances i.json --motion none --out nowhere/out.jsonl", "folder does not exist");
  expect_bad("generate --objects 12 --count 2 --seed 1 --out nowhere/out.json", "nowhere/out.json");
}

TEST_F(Cli, EmptyResultsFileFromAnEarlyKillStartsAfresh) {
  generate("i.json", 12, 2);
  write("r.jsonl", "");
  ASSERT_EQ(duet("run --instances i.json --motion none --resume --out r.jsonl").status, 0);
  ASSERT_EQ(duet("run --instances i.json --motion none --out full.jsonl").status, 0);
  EXPECT_EQ(comparable("r.jsonl"), comparable("full.jsonl"));
}

TEST_F(Cli, ResumeAcceptsAnotherSpellingOfTheSamePath) {
  generate("i.json", 12, 2);
  ASSERT_EQ(duet("run --instances ./i.json --motion none --out r.jsonl").status, 0);
  EXPECT_EQ(duet("run --instances i.json --motion none --resume --out r.jsonl").status, 0);
}

TEST_F(Cli, BadInstanceFiles) {
  generate("i.json", 12, 2);
  const std::string good = slurp(path("i.json"));
  const json doc = json::parse(good);
  struct Case {
    std::string name, text, words;
  };
  auto edit = [&](auto change) {
    json j = doc;
    change(j);
    return j.dump(1);
  };
  const std::vector<Case> cases{
      {"malformed", "{\"format\": \"duet.instances/1\", \"scene\": [}", "invalid JSON at line 1"},
      {"truncated", good.substr(0, good.size() / 2), "invalid JSON"},
      {"empty", "", "invalid JSON"},
      {"nan", [&] { std::string t = good; t.replace(t.find("\"r\": ") + 5, 6, "NaN"); return t; }(), "invalid JSON"},
      {"inf", [&] { std::string t = good; t.replace(t.find("\"r\": ") + 5, 6, "1e999"); return t; }(), "JSON"},
      {"missing key", edit([](json& j) { j["instances"][0].erase("target"); }), "/instances/0: missing key \"target\""},
      {"wrong type", edit([](json& j) { j["instances"][1]["objects"][2]["y"] = true; }),
       "/instances/1/objects/2/y: expected a number"},
      {"negative radius", edit([](json& j) { j["instances"][0]["objects"][3]["r"] = -0.02; }),
       "/instances/0/objects/3/r: expected a positive number"},
      {"overlap", edit([](json& j) { j["instances"][0]["objects"][1]["x"] = j["instances"][0]["objects"][0]["x"];
                                     j["instances"][0]["objects"][1]["y"] = j["instances"][0]["objects"][0]["y"]; }),
       "/instances/0/objects/1: object overlaps object 0"},
      {"outside", edit([](json& j) { j["instances"][0]["objects"][4]["y"] = -0.2; }),
       "/instances/0/objects/4: object is not inside the shelf"},
      {"bad target", edit([](json& j) { j["instances"][1]["target"] = 40; }), "/instances/1/target: expected an integer"},
      {"negative target", edit([](json& j) { j["instances"][1]["target"] = -1; }), "/instances/1/target"},
      {"bad format", edit([](json& j) { j["format"] = "duet.results/1"; }), "/format"},
      {"bad scene", edit([](json& j) { j["scene"]["robots"][0]["node"] = json::array({0.1}); }),
       "/scene/robots/0/node: expected [x, y]"},
      {"no instances", edit([](json& j) { j["instances"] = json::array(); }), "/instances: expected at least one"},
      {"count mismatch", edit([](json& j) { j["generator"]["count"] = 5; }), "/generator/count: says 5 instances"},
      {"huge radius", edit([](json& j) { j["scene"]["objects"]["radius_max"] = 1e30; }), "/scene/objects/radius_max"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    write("bad.json", c.text);
    expect_bad("run --instances bad.json --motion none --out out.jsonl", c.words);
    expect_bad("show --instances bad.json --out out.svg", "bad.json", "out.svg");
  }
  // The message names the file.
  write("bad.json", cases[5].text);
  EXPECT_NE(duet("run --instances bad.json --motion none --out out.jsonl").err.find("bad.json: /instances/0"),
            std::string::npos);
}

TEST_F(Cli, ExistingResultsAreNotOverwritten) {
  generate("i.json", 12, 2);
  write("r.jsonl", "precious\n");
  const Result r = duet("run --instances i.json --motion none --out r.jsonl");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--resume"), std::string::npos);
  EXPECT_EQ(slurp(path("r.jsonl")), "precious\n");
}

TEST_F(Cli, WorkersDoNotChangeResults) {
  generate("i.json", 16, 12);
  ASSERT_EQ(duet("run --instances i.json --motion none --workers 1 --out r1.jsonl").status, 0);
  ASSERT_EQ(duet("run --instances i.json --motion none --workers 2 --out r2.jsonl").status, 0);
  ASSERT_EQ(duet("run --instances i.json --motion none --workers 2 --out r3.jsonl").status, 0);
  EXPECT_EQ(comparable("r1.jsonl"), comparable("r2.jsonl"));
  EXPECT_EQ(comparable("r2.jsonl"), comparable("r3.jsonl"));
  EXPECT_EQ(comparable("r1.jsonl").size(), 1u + 12 * 4);
}

// With motion too: one worker and two give the same file, timing aside.
TEST_F(Cli, WorkersDoNotChangeResultsWithMotion) {
  generate("i.json", 12, 3, 5);
  const std::string run = "run --instances i.json --methods search,random " + std::string(kUntimed) + " --no-progress ";
  ASSERT_EQ(duet(run + "--workers 1 --out r1.jsonl").status, 0);
  ASSERT_EQ(duet(run + "--workers 2 --out r2.jsonl").status, 0);
  EXPECT_EQ(comparable("r1.jsonl"), comparable("r2.jsonl"));
  ASSERT_EQ(comparable("r1.jsonl").size(), 1u + 3 * 2);
  EXPECT_NE(slurp(path("r1.jsonl")).find("\"makespan_s\""), std::string::npos);  // with motion indeed
  // and with coordinated shared steps among them: a step whose two arms each have their delay
  int shared = 0;
  for (const std::string& line : comparable("r1.jsonl")) {
    const json record = json::parse(line);
    if (record.contains("step_arms"))
      for (const json& step : record["step_arms"]) shared += step["arms"].size() == 2;
  }
  EXPECT_GT(shared, 0);
}

// Resume with motion after a kill: finished runs are kept, the half-written
// line is dropped and run again, and the file equals the uninterrupted one.
TEST_F(Cli, ResumeWithMotionAfterATruncatedLine) {
  generate("i.json", 12, 3, 6);
  const std::string run = "run --instances i.json --methods search,distance " + std::string(kUntimed) + " --no-progress ";
  ASSERT_EQ(duet(run + "--out full.jsonl").status, 0);
  std::istringstream in(slurp(path("full.jsonl")));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 7u);
  write("part.jsonl", lines[0] + "\n" + lines[4] + "\n" + lines[2] + "\n" + lines[5].substr(0, lines[5].size() / 3));
  const Result r = duet(run + "--workers 2 --resume --out part.jsonl");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("2 resumed"), std::string::npos) << r.err;
  EXPECT_EQ(comparable("part.jsonl"), comparable("full.jsonl"));
}

// Stale temporary files of a killed run (a plain file and a mkstemp-style
// name) beside the output are neither used nor removed.
TEST_F(Cli, StaleTemporaryFilesAreLeftAlone) {
  write_instances("i.json", 12, 2);
  write("r.jsonl.tmp", "stale\n");
  write("r.jsonl.tmp.Ab12Cd", "stale too\n");
  ASSERT_EQ(duet("run --instances i.json --motion none --out r.jsonl").status, 0);
  EXPECT_EQ(slurp(path("r.jsonl.tmp")), "stale\n");
  EXPECT_EQ(slurp(path("r.jsonl.tmp.Ab12Cd")), "stale too\n");
  EXPECT_EQ(comparable("r.jsonl").size(), 1u + 2 * 4);
  EXPECT_EQ(listing(), (std::set<std::string>{"i.json", "r.jsonl", "r.jsonl.tmp", "r.jsonl.tmp.Ab12Cd"}));
}

TEST_F(Cli, ResumeAfterAKillGivesTheSameRecords) {
  generate("i.json", 20, 10);
  ASSERT_EQ(duet("run --instances i.json --motion none --out full.jsonl").status, 0);
  const std::vector<std::string> full = comparable("full.jsonl");
  // What a kill leaves: the header, the runs finished so far in the order
  // workers finished them, and half of the line in flight.
  std::istringstream in(slurp(path("full.jsonl")));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::string killed = lines[0] + "\n";
  for (std::size_t i : {7u, 3u, 1u, 2u, 12u, 30u, 5u}) killed += lines[i] + "\n";
  killed += lines[9].substr(0, lines[9].size() / 2);
  write("part.jsonl", killed);
  const Result r = duet("run --instances i.json --motion none --resume --out part.jsonl");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("7 resumed"), std::string::npos) << r.err;
  EXPECT_EQ(comparable("part.jsonl"), full);
  // Resuming a finished file changes nothing.
  ASSERT_EQ(duet("run --instances i.json --motion none --resume --out part.jsonl").status, 0);
  EXPECT_EQ(comparable("part.jsonl"), full);
}

TEST_F(Cli, ResumeRefusesOtherInputs) {
  generate("i.json", 12, 3);
  generate("j.json", 12, 3, 2);
  ASSERT_EQ(duet("run --instances i.json --motion none --out r.jsonl").status, 0);
  const std::string before = slurp(path("r.jsonl"));
  const Result r = duet("run --instances j.json --motion none --resume --out r.jsonl");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("r.jsonl: /header"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(path("r.jsonl")), before);
  const Result m = duet("run --instances i.json --motion none --methods search --resume --out r.jsonl");
  EXPECT_EQ(m.status, 2);
}

TEST_F(Cli, ShowDrawsAReadableSvg) {
  generate("i.json", 16, 3);
  ASSERT_EQ(duet("show --instances i.json --instance 1 --method greedy --out s.svg").status, 0);
  const std::string svg = slurp(path("s.svg"));
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find(">target</text>"), std::string::npos);
  EXPECT_NE(svg.find("Robot 1: T-graph"), std::string::npos);
  EXPECT_NE(svg.find("Robot 2: T-graph"), std::string::npos);
  EXPECT_NE(svg.find("GREEDY: X_R = ("), std::string::npos);
  EXPECT_NE(svg.find("Action sequence (MMAS)"), std::string::npos);
  const json inst = json::parse(slurp(path("i.json")))["instances"][1];
  EXPECT_NE(svg.find(inst["id"].get<std::string>()), std::string::npos);
}

TEST_F(Cli, RunWithMotionWritesTrajectories) {
  generate("i.json", 12, 1);
  expect_bad("run --instances i.json --motion none --trajectories traj --out out.jsonl", "needs motion");
  const Result r = duet("run --instances i.json --methods search --trajectories traj --out r.jsonl");
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream in(slurp(path("r.jsonl")));
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  const json record = json::parse(line);
  EXPECT_TRUE(record.contains("motion_queries"));
  EXPECT_TRUE(record.contains("replan_causes"));
  const std::string file = "traj/" + record["instance"].get<std::string>() + "__search.json";
  ASSERT_TRUE(fs::exists(path(file)));
  const json t = json::parse(slurp(path(file)));
  EXPECT_EQ(t["format"], "duet.trajectory/2");
  EXPECT_EQ(t["steps"].size(), record["steps"].size());
  for (const json& step : t["steps"]) {
    ASSERT_GE(step["samples"].size(), 2u);
    EXPECT_EQ(step["samples"][0].size(), 15u);  // t and 2 x 7 joints
    EXPECT_TRUE(step["carrying"].contains("1"));
  }
}

// Scale-out: n shards merged are the single-process file, timing
// fields and the header's host and date aside; with motion too.
TEST_F(Cli, ShardsMergeIntoTheSingleProcessFile) {
  generate("i.json", 16, 7);
  ASSERT_EQ(duet("run --instances i.json --motion none --out single.jsonl").status, 0);
  for (int k = 0; k < 3; ++k)
    ASSERT_EQ(duet("run --instances i.json --motion none --shard " + std::to_string(k) + "/3 --out s" +
                   std::to_string(k) + ".jsonl").status, 0);
  // The slices are disjoint and cover the sweep: 28 runs as 10 + 9 + 9.
  EXPECT_EQ(comparable("s0.jsonl").size(), 1u + 10);
  EXPECT_EQ(comparable("s2.jsonl").size(), 1u + 9);
  const Result r = duet("merge --out merged.jsonl s2.jsonl s0.jsonl s1.jsonl");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(comparable("merged.jsonl"), comparable("single.jsonl"));

  generate("m.json", 12, 2, 3);
  ASSERT_EQ(duet("run --instances m.json --methods search,distance " + std::string(kUntimed) + " --out msingle.jsonl").status, 0);
  for (int k = 0; k < 3; ++k)
    ASSERT_EQ(duet("run --instances m.json --methods search,distance " + std::string(kUntimed) + " --shard " +
                   std::to_string(k) + "/3 --out m" + std::to_string(k) + ".jsonl").status, 0);
  ASSERT_EQ(duet("merge --out mmerged.jsonl m0.jsonl m1.jsonl m2.jsonl").status, 0);
  EXPECT_EQ(comparable("mmerged.jsonl"), comparable("msingle.jsonl"));
}

TEST_F(Cli, MergeRefusesWhatIsNotOneWholeSweep) {
  generate("i.json", 12, 4);
  generate("j.json", 12, 4, 2);
  for (int k = 0; k < 2; ++k) {
    const std::string shard = " --shard " + std::to_string(k) + "/2";
    ASSERT_EQ(duet("run --instances i.json --motion none" + shard + " --out s" + std::to_string(k) + ".jsonl").status, 0);
    ASSERT_EQ(duet("run --instances j.json --motion none" + shard + " --out t" + std::to_string(k) + ".jsonl").status, 0);
  }
  expect_bad("merge --out out.jsonl s0.jsonl", "s0.jsonl: /header/shard/count: is 2 but shard 1/2 is not among");
  expect_bad("merge --out out.jsonl s0.jsonl s0.jsonl", "s0.jsonl: /header/shard/index");
  expect_bad("merge --out out.jsonl s0.jsonl t1.jsonl", "t1.jsonl: /header/");
  expect_bad("merge --out out.jsonl s0.jsonl nothing.jsonl", "nothing.jsonl");
  // A shard killed mid-run: its unfinished line, then a lost run.
  const std::string s1 = slurp(path("s1.jsonl"));
  write("s1.jsonl", s1.substr(0, s1.size() - 20));
  expect_bad("merge --out out.jsonl s0.jsonl s1.jsonl", "s1.jsonl: /line/9: ends in an unfinished record");
  write("s1.jsonl", s1.substr(0, s1.rfind('\n', s1.size() - 2) + 1));
  expect_bad("merge --out out.jsonl s0.jsonl s1.jsonl", "s1.jsonl: (document): misses run");
  // A run that ended in an internal error must be rerun, not merged.
  {
    std::istringstream in(s1);
    std::string text, line;
    for (int k = 1; std::getline(in, line); ++k) {
      if (k == 3) {
        json r = json::parse(line);
        r["success"] = false;
        r["failure"] = "internal error: injected";
        line = r.dump();
      }
      text += line + "\n";
    }
    write("s1.jsonl", text);
  }
  expect_bad("merge --out out.jsonl s0.jsonl s1.jsonl", "s1.jsonl: /line/3/failure: is an internal error");
  // Shard fields that make no sense.
  {
    std::string text = slurp(path("s0.jsonl"));
    const std::size_t at = text.find("\"shard\":{\"count\":2");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, std::string("\"shard\":{\"count\":2").size(), "\"shard\":{\"count\":0");
    write("z0.jsonl", text);
  }
  expect_bad("merge --out out.jsonl z0.jsonl s1.jsonl", "z0.jsonl: /line/1/header/shard/count: expected an integer in [1, ");
  write("s1.jsonl", s1);
  write("out.jsonl", "");
  const Result r = duet("merge --out out.jsonl s0.jsonl s1.jsonl");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("already exists"), std::string::npos) << r.err;
}

// merge --check: one line per shard saying what it holds, exit 0
// only when merge would succeed, 1 while shards are missing or unfinished,
// and never a file written; files of another sweep are still bad input.
TEST_F(Cli, MergeCheckSaysWhichShardsAreMissingOrUnfinished) {
  generate("i.json", 12, 5);
  generate("j.json", 12, 5, 2);
  for (int k = 0; k < 4; ++k)
    ASSERT_EQ(duet("run --instances i.json --motion none --shard " + std::to_string(k) + "/4 --out s" +
                   std::to_string(k) + ".jsonl").status, 0);
  ASSERT_EQ(duet("run --instances j.json --motion none --shard 1/4 --out t1.jsonl").status, 0);
  const std::string s2 = slurp(path("s2.jsonl"));
  write("s2.jsonl", s2.substr(0, s2.size() - 20));  // killed while writing its last record
  const std::set<std::string> before = listing();
  Result r = duet("merge --check s0.jsonl s2.jsonl s1.jsonl");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.out.find("shard 0/4: s0.jsonl: 5 of 5 runs: complete"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("shard 2/4: s2.jsonl: 4 of 5 runs, the last line cut off: unfinished"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("shard 3/4: missing"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("incomplete: shards 2, 3 of 4"), std::string::npos) << r.out;
  EXPECT_EQ(listing(), before);
  // Resumed and complete: exit 0, and merge then succeeds.
  ASSERT_EQ(duet("run --instances i.json --motion none --shard 2/4 --resume --out s2.jsonl").status, 0);
  r = duet("merge --check s0.jsonl s1.jsonl s2.jsonl s3.jsonl");
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("all 4 shards complete"), std::string::npos) << r.out;
  ASSERT_EQ(duet("merge --out merged.jsonl s0.jsonl s1.jsonl s2.jsonl s3.jsonl").status, 0);
  // Bad input stays bad input.
  expect_bad("merge --check s0.jsonl t1.jsonl", "t1.jsonl: /header/");
  expect_bad("merge --check s0.jsonl s0.jsonl", "s0.jsonl: /header/shard/index");
  expect_bad("merge --check --out x.jsonl s0.jsonl", "--out");
  expect_bad("merge s0.jsonl", "--out");
  EXPECT_FALSE(fs::exists(path("x.jsonl")));
}

// duet report: the analysis from the tool, wherever it runs (the
// installed copy of analysis/ beside the binary, else the source tree); a
// file that cannot be read is one line and exit 2.
TEST_F(Cli, ReportRunsTheAnalysisOnResultsFiles) {
  generate("i.json", 12, 3);
  ASSERT_EQ(duet("run --instances i.json --motion none --out r.jsonl").status, 0);
  const Result r = duet("report --out rep r.jsonl");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"report.md", "table1.md", "statistics.json"}) EXPECT_TRUE(fs::exists(path("rep") / f)) << f;
  expect_bad("report --out rep2 missing.jsonl", "missing.jsonl: (document): is not a results file that can be read", "rep2");
  write("bad.jsonl", "{\"format\": \"duet.other/1\"}\n");
  const Result bad = duet("report --out rep3 bad.jsonl");
  EXPECT_EQ(bad.status, 2) << bad.err;
  EXPECT_NE(bad.err.find("bad.jsonl"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(path("rep3") / "report.md"));
}

// Results headers carry the commit that was built (read at build time, not
// at configure time), with a digest of the diff when the tree is dirty.
TEST_F(Cli, VersionNamesTheCommitBuilt) {
  const std::string git = "git -C '" DUET_SOURCE_DIR "' ";
  if (std::system((git + "rev-parse HEAD >'" + path("head.txt").string() + "' 2>/dev/null").c_str()) != 0)
    GTEST_SKIP() << "not a git checkout";
  std::string head = slurp(path("head.txt"));
  head.erase(head.find_last_not_of("\n") + 1);
  const bool dirty = std::system((git + "diff HEAD --quiet").c_str()) != 0;
  const Result r = duet("--version");
  ASSERT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("(" + head + (dirty ? "-dirty-" : ")")), std::string::npos) << r.out << " vs " << head;
  generate("i.json", 12, 1);
  ASSERT_EQ(duet("run --instances i.json --motion none --methods search --out r.jsonl").status, 0);
  const json header = json::parse(slurp(path("r.jsonl")).substr(0, slurp(path("r.jsonl")).find('\n')))["header"];
  EXPECT_EQ(header["commit"].get<std::string>().substr(0, head.size()), head);
}

TEST_F(Cli, ReproduceRefusesAFileAsItsFolder) {
  write("taken", "not a folder");
  expect_bad("reproduce --motion none --out taken", "taken: (document): is not a folder", "taken/results-n12.jsonl");
  EXPECT_EQ(slurp(path("taken")), "not a folder");
}

TEST_F(Cli, ReproduceAtTaskLevel) {
  const Result r = duet("reproduce --motion none --out rep");
  ASSERT_EQ(r.status, 0) << r.err;
  for (int n : {12, 16, 20}) {
    EXPECT_TRUE(fs::exists(path("rep/instances-n" + std::to_string(n) + ".json")));
    EXPECT_EQ(comparable("rep/results-n" + std::to_string(n) + ".jsonl").size(), 1u + 30 * 4);
  }
  // Table I as the analysis wrote it (its one implementation), on stdout.
  EXPECT_NE(r.out.find("## N = 20"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| SEARCH | GREEDY | DISTANCE | RANDOM |"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(path("rep/views")));  // task-level runs have no trajectories
}

// With motion, reproduce writes the 3-D pages of the first instance of each N by SEARCH and
// DISTANCE, each the page of its run's re-run, and report.md links them.
TEST_F(Cli, ReproduceWritesViewPagesAndLinksThem) {
  if (!view_assets::available()) GTEST_SKIP() << "built without the viewer (DUET_BUILD_VIEW=OFF)";
  const Result r = duet("reproduce --count 1 --out rep");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  const std::string report = slurp(path("rep/report.md"));
  const json info = json::parse(slurp(path("rep/run-info.json")));
  ASSERT_EQ(info["views"].size(), 6u);
  for (const json& page : info["views"]) {
    const std::string name = page.get<std::string>();
    ASSERT_TRUE(fs::exists(path("rep/" + name))) << name;
    EXPECT_NE(report.find("(" + name + ")"), std::string::npos) << name;
    const std::string file = fs::path(name).stem().string();
    const std::string id = file.substr(0, file.find("__")), method = file.substr(file.find("__") + 2);
    const std::string n = id.substr(1, id.find('-') - 1);
    ASSERT_EQ(duet("view --instances rep/instances-n" + n + ".json --results rep/results-n" + n + ".jsonl --instance " +
                   id + " --method " + method + " --out again.html")
                  .status,
              0);
    EXPECT_EQ(slurp(path("again.html")), slurp(path("rep/" + name))) << name;
  }
}

// --- Input that cannot escape or lie: one line, exit 2, nothing written ---

std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

// Case 1: instance ids name trajectory files, DIR/<id>__<method>.json.
TEST_F(Cli, UnsafeInstanceIdsAreRefused) {
  write_instances("i.json", 12, 1);
  const json doc = json::parse(slurp(path("i.json")));
  const auto with_id = [&](const std::string& name, const std::string& id) {
    json j = doc;
    j["instances"][0]["id"] = id;
    write(name, j.dump(1));
  };
  with_id("escape.json", "../../escaped");
  with_id("slash.json", "a/b");
  with_id("dash.json", "-rf");
  const std::string rule = "an instance id names files, so it must be 1 to 128 characters from [A-Za-z0-9._-], "
                           "the first a letter or a digit; found ";
  // With motion, as --trajectories needs: t1/t2/../../ is this folder.
  expect_bad("run --instances escape.json --methods search --trajectories t1/t2 --out out.jsonl",
             "escape.json: /instances/0/id: " + rule + "\"../../escaped\"");
  EXPECT_FALSE(fs::exists(path("escaped__search.json")));
  EXPECT_FALSE(fs::exists(path("t1")));
  expect_bad("run --instances slash.json --methods search --trajectories traj --out out.jsonl",
             "slash.json: /instances/0/id: " + rule + "\"a/b\"");
  EXPECT_FALSE(fs::exists(path("traj")));
  expect_bad("run --instances slash.json --methods search --motion none --out out.jsonl", "slash.json: /instances/0/id: ");
  expect_bad("run --instances dash.json --methods search --motion none --out out.jsonl",
             "dash.json: /instances/0/id: " + rule + "\"-rf\"");
  expect_bad("show --instances slash.json --out out.svg", "slash.json: /instances/0/id: ", "out.svg");
  expect_bad("generate --scene slash.json --objects 12 --count 1 --seed 1 --out out.json", "slash.json: /instances/0/id: ",
             "out.json");
}

// Case 2: nan was stored as null and the sweep could never be resumed.
TEST_F(Cli, TimeLimitMustBeFiniteAndPositive) {
  write_instances("i.json", 12, 1);
  for (const std::string t : {"nan", "NaN", "inf", "infinity", "1e999", "-1", "0", "0.0", "abc", "5s", ""})
    expect_bad("run --instances i.json --methods search --motion none --time-limit '" + t + "' --out out.jsonl",
               "--time-limit: (document): expected a finite positive number of seconds, found \"" + t + "\"");
  ASSERT_EQ(duet("run --instances i.json --methods search --motion none --time-limit 0.5 --out r.jsonl").status, 0);
  EXPECT_EQ(json::parse(first_line(slurp(path("r.jsonl"))))["header"]["parameters"]["time_limit_s"], 0.5);
  EXPECT_EQ(duet("run --instances i.json --methods search --motion none --time-limit 0.5 --resume --out r.jsonl").status, 0);
}

// Case 3: scenes and instances that no Panda could execute.
TEST_F(Cli, ImpossibleScenesAreRefused) {
  write_instances("i.json", 12, 1);
  const json doc = json::parse(slurp(path("i.json")));
  struct Case {
    std::string name;
    std::function<void(json&)> change;  // of the scene
    std::string words;                  // pointer in the scene, and the message's start
  };
  const std::vector<Case> scene_cases{
      {"grasp above the objects", [](json& s) { s["grasp_height"] = 5.0; },
       "/grasp_height: must be above 0 and below objects.height_min (0.1) and shelf.height (0.85)"},
      {"standby above the ceiling", [](json& s) { s["standby_height"] = 5.0; },
       "/standby_height: must be above 0 and below shelf.height (0.85), found 5.0"},
      {"objects wider than the hand", [](json& s) { s["objects"]["radius_max"] = 0.045; },
       "/objects/radius_max: objects of radius 0.045 do not fit the open hand"},
      {"standby out of range", [](json& s) { s["robots"][0]["standby"][0] = 10.0; },
       "/robots/0/standby/0: joint 1 of robot 1's standby is 10.0 rad, outside its upper limit 2.8973"},
      {"standby on a limit", [](json& s) { s["robots"][1]["standby"][6] = 2.8973; },
       "/robots/1/standby/6: joint 7 of robot 2's standby is 2.8973 rad, 0 rad inside its upper limit"},
      {"no place slot", [](json& s) { s["robots"][0]["place_slots"] = json::array(); },
       "/robots/0/place_slots: robot 1 has no place slot"},
      {"slot in the shelf", [](json& s) { s["robots"][1]["place_slots"][3] = json::array({0.1, 0.25, 0.0}); },
       "/robots/1/place_slots/3: place slot [0.1, 0.25, 0.0] is on the shelf"},
      {"slot on a side wall", [](json& s) { s["robots"][0]["place_slots"][0] = json::array({-0.56, 0.1, 0.3}); },
       "/robots/0/place_slots/0: place slot [-0.56, 0.1, 0.3] is on the shelf"},
      {"standby arms inside each other", [](json& s) { s["robots"][1]["base"] = s["robots"][0]["base"]; },
       "/robots/1/standby: robot 2's standby configuration is not collision-free (robot 1 link"},
      {"standby arm in the floor", [](json& s) { s["robots"][0]["standby"][1] = 1.6; },
       "/robots/0/standby: robot 1's standby configuration is not collision-free (robot 1 "},
  };
  for (const Case& c : scene_cases) {
    SCOPED_TRACE(c.name);
    json inst = doc;
    c.change(inst["scene"]);
    write("bad.json", inst.dump(1));
    expect_bad("run --instances bad.json --methods search --motion none --out out.jsonl", "bad.json: /scene" + c.words);
    json scene = doc["scene"];
    c.change(scene);
    write("scene.json", scene.dump(1));
    expect_bad("generate --scene scene.json --objects 12 --count 1 --seed 1 --out out.json", "scene.json: " + c.words,
               "out.json");
  }
  const std::vector<Case> instance_cases{
      {"object wider than the hand", [](json& j) { j["instances"][0]["objects"][3]["r"] = 0.045; },
       "/instances/0/objects/3/r: object 3 does not fit the open hand: 2 x r + 2 x 0.005 m clearance must be at most "
       "the Panda hand's 0.08 m opening (r <= 0.035), found 0.045"},
      {"robot node on an object",
       [](json& j) {
         const json& o = j["instances"][0]["objects"][3];
         j["scene"]["robots"][1]["node"] = json::array({o["x"], o["y"]});
       },
       "/instances/0/objects/3: object 3 is within r + tgraph.margin"},
  };
  for (const Case& c : instance_cases) {
    SCOPED_TRACE(c.name);
    json inst = doc;
    c.change(inst);
    write("bad.json", inst.dump(1));
    expect_bad("run --instances bad.json --methods search --motion none --out out.jsonl", "bad.json: " + c.words);
  }
  EXPECT_NE(duet("run --instances bad.json --methods search --motion none --out out.jsonl").err.find("of robot 2's node"),
            std::string::npos);
}

// Case 4: a stale symlink at the old temporary name <out>.tmp is never written through.
TEST_F(Cli, TemporaryFilesNeverFollowSymlinks) {
  write("victim.txt", "precious\n");
  for (const char* link : {"g.json.tmp", "r.jsonl.tmp", "k.jsonl.tmp", "m.jsonl.tmp"})
    fs::create_symlink("victim.txt", path(link));
  ASSERT_EQ(duet("generate --scene paper --objects 12 --count 1 --seed 1 --out g.json").status, 0);
  EXPECT_EQ(slurp(path("victim.txt")), "precious\n");
  EXPECT_EQ(json::parse(slurp(path("g.json")))["format"], "duet.instances/1");
  write_instances("i.json", 12, 2);
  const Result r = duet("run --instances i.json --motion none --out r.jsonl");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(slurp(path("victim.txt")), "precious\n");
  EXPECT_EQ(comparable("r.jsonl").size(), 1u + 2 * 4);
  // --resume rewrites the killed file atomically before appending.
  const std::string full = slurp(path("r.jsonl"));
  write("k.jsonl", full.substr(0, full.find('\n', full.find('\n') + 1) + 20));
  ASSERT_EQ(duet("run --instances i.json --motion none --resume --out k.jsonl").status, 0);
  EXPECT_EQ(comparable("k.jsonl"), comparable("r.jsonl"));
  ASSERT_EQ(duet("merge --out m.jsonl r.jsonl").status, 0);
  EXPECT_EQ(slurp(path("victim.txt")), "precious\n");
  // No temporary file is left beside them.
  EXPECT_EQ(listing(), (std::set<std::string>{"victim.txt", "g.json", "g.json.tmp", "i.json", "r.jsonl", "r.jsonl.tmp",
                                              "k.jsonl", "k.jsonl.tmp", "m.jsonl", "m.jsonl.tmp"}));
}

// Case 4: a symlink at --out, dangling or not, is refused; its target is neither created nor written.
TEST_F(Cli, ASymlinkAtOutIsRefused) {
  write_instances("i.json", 12, 1);
  fs::create_symlink("target.jsonl", path("r.jsonl"));
  expect_bad("run --instances i.json --methods search --motion none --out r.jsonl",
             "r.jsonl: (document): is a symbolic link", "r.jsonl");
  EXPECT_FALSE(fs::exists(path("target.jsonl")));
  write("target.jsonl", "precious\n");
  expect_bad("run --instances i.json --methods search --motion none --resume --out r.jsonl",
             "r.jsonl: (document): is a symbolic link", "r.jsonl");
  EXPECT_EQ(slurp(path("target.jsonl")), "precious\n");
  EXPECT_TRUE(fs::is_symlink(path("r.jsonl")));
}

// Case 5: an empty method name and an empty --shard are errors, not ignored.
TEST_F(Cli, EmptyMethodNamesAndShardsAreRefused) {
  write_instances("i.json", 12, 1);
  for (const std::string m : {"search,", ",search", "search,,greedy", ","})
    expect_bad("run --instances i.json --motion none --methods '" + m + "' --out out.jsonl",
               "--methods: (document): empty method name in \"" + m + "\"");
  expect_bad("run --instances i.json --motion none --methods search --shard '' --out out.jsonl",
             "--shard: (document): expected i/n with 0 <= i < n, got \"\"");
}

// Case 5: a folder where a file is read is named as one (it was "invalid JSON").
TEST_F(Cli, AFolderIsNotAFile) {
  fs::create_directories(path("adir"));
  const std::string line = "adir: (document): is a folder, not a file";
  expect_bad("run --instances adir --motion none --out out.jsonl", line);
  expect_bad("show --instances adir --out out.svg", line, "out.svg");
  expect_bad("generate --scene adir --objects 12 --count 1 --seed 1 --out out.json", line, "out.json");
  expect_bad("calibrate --scene adir --out out.json", line, "out.json");
  expect_bad("merge --out out.jsonl adir", line);
}

}  // namespace
}  // namespace duet

// duet study (DESIGN §12, §14): one cell per distinct scene, an instance set
// and a results file per (cell, N, scaling), the keys really set; resumable;
// shards merged into the bytes of the unsharded study.
namespace duet {
namespace {

const char* const kStudyPlan = R"({"format": "duet.study-plan/1", "scene": "paper-v1", "objects": [12], "count": 6,
  "seed": 3, "motion": "none", "methods": ["search", "random"],
  "axes": [{"name": "gripper radius", "key": "tgraph.gripper_radius", "values": [0.03, 0.06]},
           {"name": "target region", "values": [{"label": "whole", "x": 0.0, "set": {"target_region.y_min": 0.0}},
                                                {"label": "back", "x": 0.3, "set": {"target_region.y_min": 0.3}}]}]})";

TEST_F(Cli, StudyRunsEveryCellAndIsResumableAndShardable) {
  write("plan.json", kStudyPlan);
  const Result r = duet("study --plan plan.json --out st --no-progress");
  ASSERT_EQ(r.status, 0) << r.err;
  const json index = json::parse(slurp(path("st/study.json")));
  // The base scene (0.06, whole shelf) is one cell for both axes.
  ASSERT_EQ(index["cells"].size(), 3u);
  EXPECT_EQ(index["axes"][0]["values"][1]["cell"], index["axes"][1]["values"][0]["cell"]);
  EXPECT_EQ(index["axes"][0]["values"][0]["x"], 0.03);
  for (const json& cell : index["cells"]) {
    ASSERT_EQ(cell["files"].size(), 1u);
    const json set = json::parse(slurp(path("st/" + cell["files"][0]["instances"].get<std::string>())));
    EXPECT_EQ(set["generator"]["draws"]["accepted"], 6);
    const std::vector<std::string> lines = comparable("st/" + cell["files"][0]["results"].get<std::string>());
    EXPECT_EQ(lines.size(), 1u + 6 * 2);
    if (cell["id"] == "gripper-radius-0") {
      EXPECT_EQ(set["scene"]["tgraph"]["gripper_radius"], 0.03);
    }
    if (cell["id"] == "target-region-1") {
      for (const json& inst : set["instances"]) EXPECT_GE(inst["objects"][inst["target"].get<int>()]["y"].get<double>(), 0.3);
    }
  }
  EXPECT_TRUE(fs::exists(path("st/report/regimes.md")));
  EXPECT_TRUE(fs::exists(path("st/report/gripper-radius.svg")));
  // The records (the header names the folder's instance file).
  const auto records = [&](const std::string& name) {
    std::vector<std::string> lines = comparable(name);
    lines.erase(lines.begin());
    return lines;
  };
  const std::vector<std::string> whole = records("st/target-region-1/results-n12-v1.jsonl");

  // Again: refused without --resume, nothing to do with it.
  EXPECT_EQ(duet("study --plan plan.json --out st --no-progress").status, 2);
  ASSERT_EQ(duet("study --plan plan.json --out st --no-progress --resume").status, 0);
  EXPECT_EQ(records("st/target-region-1/results-n12-v1.jsonl"), whole);

  // Two shards, then the resume that merges them: the unsharded records.
  ASSERT_EQ(duet("study --plan plan.json --out sh --no-progress --shard 0/2").status, 0);
  EXPECT_FALSE(fs::exists(path("sh/report")));
  ASSERT_EQ(duet("study --plan plan.json --out sh --no-progress --shard 1/2").status, 0);
  ASSERT_EQ(duet("study --plan plan.json --out sh --no-progress --resume").status, 0);
  EXPECT_TRUE(records("sh/target-region-1/results-n12-v1.jsonl") == whole);
  EXPECT_TRUE(fs::exists(path("sh/report/claims.md")));
}

TEST_F(Cli, StudyRefusesBadPlansWithOneLine) {
  const auto plan_with = [&](const std::function<void(json&)>& edit) {
    json plan = json::parse(kStudyPlan);
    edit(plan);
    write("plan.json", plan.dump());
    return std::string("study --plan plan.json --out st --no-progress");
  };
  expect_bad(plan_with([](json& p) { p["axes"][0]["key"] = "tgraph.gripper_radiu"; }),
             "plan.json: /axes/0/values/0/set/tgraph.gripper_radiu: the scene has no key", "st");
  expect_bad(plan_with([](json& p) { p["axes"][0] = json::parse(R"({"name": "sep", "key": "layout.node_separation", "values": [0.1]})"); }),
             "plan.json: /axes/0/values/0/layout: nodes 0.100 m", "st");
  expect_bad(plan_with([](json& p) { p["axes"][0] = json::parse(R"({"name": "r", "key": "objects.radius_max", "values": [0.035, 0.05]})"); }),
             "plan.json: /axes/0/values/1/scene/objects/radius_max", "st");
  expect_bad(plan_with([](json& p) { p["methods"] = {"search", "nope"}; }), "/methods/1: unknown method \"nope\"", "st");
  expect_bad(plan_with([](json& p) { p["axes"][1]["values"][0] = 0.5; }), "/axes/1/values/0: a number needs the axis' \"key\"", "st");
  expect_bad(plan_with([](json& p) { p["colour"] = 1; }), "unknown key \"colour\"", "st");
  expect_bad(plan_with([](json& p) { p["format"] = "duet.study/1"; }), "/format: expected \"duet.study-plan/1\"", "st");
  expect_bad(plan_with([](json& p) { p["velocity_scalings"] = {1.0, 1.5}; }), "/velocity_scalings/1: must be at most 1", "st");
}

}  // namespace
}  // namespace duet

namespace duet {
namespace {

// The methods beyond the paper by name, and `duet durations`:
// a fit on timed runs that, checked on the same runs, reports what the fit
// reported; bad input is one line.
TEST_F(Cli, MethodsBeyondThePaperRunByNameAndDurationsFitsTheirModel) {
  generate("i.json", 12, 3, 5);
  const Result r = duet("run --instances i.json --methods search-l,makespan --param makespan.pick_s=0.5 "
                        "--no-progress --out m.jsonl");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = comparable("m.jsonl");
  ASSERT_EQ(lines.size(), 1u + 3 * 2);
  const json header = json::parse(lines[0])["header"];
  EXPECT_EQ(header["methods"][0]["label"], "SEARCH-L");
  EXPECT_EQ(header["methods"][1]["name"], "makespan");
  EXPECT_EQ(header["methods"][1]["parameters"]["pick_s"], 0.5);
  EXPECT_EQ(header["methods"][1]["parameters"].size(), 15u);  // node_limit, 12 coefficients, overlap, exponent

  const Result fit = duet("durations --results m.jsonl --instances i.json --out model.json");
  ASSERT_EQ(fit.status, 0) << fit.err;
  const json model = json::parse(slurp(path("model.json")));
  EXPECT_EQ(model["format"], "duet.duration-model/1");
  EXPECT_GT(model["single_action_steps"].get<int>(), 12);
  const Result check = duet("durations --model model.json --results m.jsonl --instances i.json --out check.json");
  ASSERT_EQ(check.status, 0) << check.err;
  const json checked = json::parse(slurp(path("check.json")));
  EXPECT_EQ(checked["lines"], model["lines"]);
  EXPECT_EQ(checked["overlap_s"], model["overlap_s"]);
  EXPECT_EQ(checked["accuracy"], model["accuracy"]);

  generate("other.json", 12, 3, 6);
  expect_bad("durations --results m.jsonl --instances other.json --out x.json", "digests differ", "x.json");
  expect_bad("durations --results m.jsonl --out x.json", "one per --results", "x.json");
  expect_bad("durations --out x.json", "no runs given", "x.json");
  ASSERT_EQ(duet("run --instances i.json --methods search-l --motion none --no-progress --out t.jsonl").status, 0);
  expect_bad("durations --results t.jsonl --instances i.json --out x.json", "task-level runs", "x.json");
  expect_bad("durations --model i.json --results m.jsonl --instances i.json --out x.json", "not a duration model",
             "x.json");
}

}  // namespace
}  // namespace duet

namespace duet {
namespace {

// duet view: one self-contained page, the same from the trajectory
// file and from re-running the results file's run; bad input is one line.
// (tests/browser/test_view_page.py loads the page in Chromium.)
TEST_F(Cli, ViewWritesOneSelfContainedPageAndRefusesBadInput) {
  if (!view_assets::available()) GTEST_SKIP() << "built without the viewer (DUET_BUILD_VIEW=OFF)";
  generate("i.json", 12, 2);
  ASSERT_EQ(duet("run --instances i.json --methods search --no-progress --trajectories traj --out r.jsonl").status, 0);
  const json set = json::parse(slurp(path("i.json")));
  const std::string id = set["instances"][0]["id"], traj = "traj/" + id + "__search.json";
  const Result r = duet("view --trajectory " + traj + " --out page.html");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string page = slurp(path("page.html"));
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(page.find("REVISION=\"111\""), std::string::npos);  // three.js embedded, not fetched
  EXPECT_EQ(page.find("<script src"), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);
  // Six scripts (error hook, three.js, OrbitControls, data, viewer, probe), each closed once: no
  // "</script" inside the data or the libraries.
  auto count = [&](const std::string& s) {
    std::size_t n = 0;
    for (std::size_t at = page.find(s); at != std::string::npos; at = page.find(s, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("<script"), 6u);
  EXPECT_EQ(count("</script>"), 6u);
  const std::size_t open = page.find("<script type=\"application/json\" id=\"duet-data\">");
  ASSERT_NE(open, std::string::npos);
  const std::size_t begin = page.find('>', open) + 1, end = page.find("</script>", begin);
  const json data = json::parse(page.substr(begin, end - begin));
  const json t = json::parse(slurp(path(traj)));
  EXPECT_EQ(data["format"], "duet.view/1");
  EXPECT_EQ(data["steps"].size(), t["steps"].size());
  EXPECT_EQ(data["objects"], t["objects"]);
  EXPECT_EQ(data["panda"]["dh"].size(), 7u);
  EXPECT_EQ(data["tgraph"].size(), 2u);

  // Re-running the run from the results file gives the same page, byte for byte.
  ASSERT_EQ(duet("view --instances i.json --results r.jsonl --instance " + id + " --method search --out again.html").status, 0);
  EXPECT_EQ(slurp(path("again.html")), page);

  // Bad input: one line, exit 2, no page.
  expect_bad("view --out p.html", "give either --trajectory", "p.html");
  expect_bad("view --trajectory " + traj + " --results r.jsonl --out p.html", "give either --trajectory", "p.html");
  expect_bad("view --instances i.json --results r.jsonl --method search --out p.html", "--instance", "p.html");
  expect_bad("view --trajectory missing.json --out p.html", "missing.json", "p.html");
  expect_bad("view --trajectory r.jsonl --out p.html", "r.jsonl", "p.html");
  write("other.json", json{{"format", "duet.results/1"}}.dump());
  expect_bad("view --trajectory other.json --out p.html", "duet.trajectory/2", "p.html");
  json bad = t;
  bad["steps"][0]["samples"][1] = json::array({0.01, 0.2, 0.3});
  write("bad.json", bad.dump());
  expect_bad("view --trajectory bad.json --out p.html", "/steps/0/samples/1", "p.html");
  bad = t;
  bad["steps"][0]["actions"][0]["robot"] = 3;
  write("bad.json", bad.dump());
  expect_bad("view --trajectory bad.json --out p.html", "/steps/0/actions/0/robot", "p.html");
  expect_bad("view --instances i.json --results r.jsonl --instance " + id + " --method distance --out p.html",
             "no method \"distance\"", "p.html");
  expect_bad("view --instances i.json --results r.jsonl --instance nope --method search --out p.html", "no instance",
             "p.html");
  generate("j.json", 12, 2, 7);
  expect_bad("view --instances j.json --results r.jsonl --instance " + id + " --method search --out p.html",
             "is not the instance set", "p.html");
  ASSERT_EQ(duet("run --instances i.json --methods search --motion none --no-progress --out task.jsonl").status, 0);
  expect_bad("view --instances i.json --results task.jsonl --instance " + id + " --method search --out p.html",
             "task-level", "p.html");
  // A failed rename: the page is computed and written to its temporary file, and the
  // final rename onto an existing folder fails; one line, exit 2, the temporary file removed.
  fs::create_directories(path("afolder"));
  expect_bad("view --trajectory " + traj + " --out afolder", "is a folder", "afolder");
  EXPECT_TRUE(fs::is_empty(path("afolder")));
}

// duet view --replan (a failed pick): the scene before the replan's step, the
// failing arm at its nearest colliding IK solution, the caption and the
// contacts; an entry it cannot show is one line naming the file and pointer.
TEST_F(Cli, ViewShowsAFailedPickAndRefusesAReplanItCannotShow) {
  if (!view_assets::available()) GTEST_SKIP() << "built without the viewer (DUET_BUILD_VIEW=OFF)";
  generate("i.json", 20, 6, 101);
  ASSERT_EQ(duet("run --instances i.json --methods search --no-progress --out r.jsonl").status, 0);
  // The first collision replan with a nearest colliding solution, and a run without replans.
  std::vector<std::string> lines;
  {
    std::istringstream in(slurp(path("r.jsonl")));
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  int line = 0, k = -1, calm = 0;  // 1-based line numbers
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const json r = json::parse(lines[i]);
    if (r["replan_log"].empty() && !calm) calm = static_cast<int>(i) + 1;
    for (std::size_t e = 0; e < r["replan_log"].size() && k < 0; ++e)
      if (r["replan_log"][e].contains("nearest")) {
        line = static_cast<int>(i) + 1;
        k = static_cast<int>(e);
      }
  }
  ASSERT_GE(k, 0) << "no replan with a nearest colliding solution in 6 runs (N = 20, seed 101)";
  ASSERT_GT(calm, 0) << "no run without a replan";
  const json record = json::parse(lines[static_cast<std::size_t>(line - 1)]);
  const json& entry = record["replan_log"][static_cast<std::size_t>(k)];
  const std::string id = record["instance"], contact = entry["nearest"]["contact"];
  const std::string rerun = "view --instances i.json --results r.jsonl --instance " + id + " --method search";
  const Result r = duet(rerun + " --replan " + std::to_string(k) + " --out failed.html");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  const std::string page = slurp(path("failed.html"));
  const std::string caption = "robot " + std::to_string(entry["robot"].get<int>()) + " cannot pick object " +
                              std::to_string(entry["object"].get<int>()) + " (step " + std::to_string(entry["step"].get<int>()) +
                              "): " + std::to_string(entry["solutions"].get<int>()) +
                              " IK solutions, all colliding; the nearest touches: " + contact;
  EXPECT_NE(page.find(caption), std::string::npos) << caption;
  EXPECT_EQ(page.find("<script src"), std::string::npos);
  EXPECT_NE(page.find("REVISION=\"111\""), std::string::npos);
  const auto data_of = [](const std::string& text) {
    const std::size_t open = text.find("<script type=\"application/json\" id=\"duet-data\">");
    if (open == std::string::npos) return json();
    const std::size_t begin = text.find('>', open) + 1, end = text.find("</script>", begin);
    return json::parse(text.substr(begin, end - begin));
  };
  const json data = data_of(page);
  ASSERT_TRUE(data.is_object());
  const json& f = data["failure"];
  EXPECT_EQ(f["caption"], caption);
  EXPECT_EQ(f["nearest"]["q"], entry["nearest"]["q"]);
  EXPECT_EQ(f["nearest"]["contact"], contact);
  EXPECT_EQ(f["piece"].get<std::string>() + " / " + f["touches"].get<std::string>(), contact);
  EXPECT_EQ(f["robot"], entry["robot"]);
  EXPECT_EQ(f["replan"], k);
  EXPECT_EQ(data["steps"].size(), entry["step"].get<std::size_t>());  // the steps executed before the replan's
  // The top 5 contacts, most solutions first, and the contact named in them all.
  ASSERT_EQ(f["contacts"].size(), std::min<std::size_t>(5, entry["contacts"].size()));
  for (std::size_t i = 0; i < f["contacts"].size(); ++i) {
    EXPECT_EQ(entry["contacts"][f["contacts"][i][0].get<std::string>()], f["contacts"][i][1]);
    if (i > 0) {
      EXPECT_GE(f["contacts"][i - 1][1].get<int>(), f["contacts"][i][1].get<int>());
    }
  }
  EXPECT_TRUE(entry["contacts"].contains(contact));
  // Without --replan the page is the run's, as before.
  ASSERT_EQ(duet(rerun + " --out whole.html").status, 0);
  const json whole = data_of(slurp(path("whole.html")));
  EXPECT_FALSE(whole.contains("failure"));
  EXPECT_GE(whole["steps"].size(), data["steps"].size());

  // Bad input: one line naming the file and the pointer, exit 2, no page.
  const std::string at = "/line/" + std::to_string(line) + "/replan_log";
  const auto n = record["replan_log"].size();
  expect_bad(rerun + " --replan " + std::to_string(n) + " --out p.html",
             "r.jsonl: " + at + ": has no entry " + std::to_string(n) + " (--replan takes 0 to " + std::to_string(n - 1) + ")",
             "p.html");
  expect_bad(rerun + " --replan -1 --out p.html", "--replan", "p.html");
  expect_bad(rerun + " --replan one --out p.html", "--replan", "p.html");
  expect_bad("view --trajectory t.json --replan 0 --out p.html", "a trajectory file has no replan_log", "p.html");
  const std::string calm_id = json::parse(lines[static_cast<std::size_t>(calm - 1)])["instance"];
  expect_bad("view --instances i.json --results r.jsonl --instance " + calm_id + " --method search --replan 0 --out p.html",
             "r.jsonl: /line/" + std::to_string(calm) + "/replan_log: is empty", "p.html");
  // An entry without a nearest solution: an unreachable pick, or a file written before they were kept.
  const auto rewrite = [&](const std::string& name, const std::function<void(json&)>& change) {
    std::vector<std::string> copy = lines;
    json changed = record;
    change(changed["replan_log"][static_cast<std::size_t>(k)]);
    if (changed["replan_log"][static_cast<std::size_t>(k)]["cause"] == "unreachable") {
      json& causes = changed["replan_causes"];
      if (causes["collision"].get<int>() == 1) causes.erase("collision");
      else causes["collision"] = causes["collision"].get<int>() - 1;
      causes["unreachable"] = causes.value("unreachable", 0) + 1;
    }
    copy[static_cast<std::size_t>(line - 1)] = changed.dump();
    std::string text;
    for (const std::string& l : copy) text += l + "\n";
    write(name, text);
  };
  rewrite("unreachable.jsonl", [](json& e) {
    e["cause"] = "unreachable";
    e["solutions"] = 0;
    e["collisions"] = json::object();
    e.erase("contacts");
    e.erase("nearest");
  });
  const std::string pointer = at + "/" + std::to_string(k);
  expect_bad("view --instances i.json --results unreachable.jsonl --instance " + id + " --method search --replan " +
                 std::to_string(k) + " --out p.html",
             "unreachable.jsonl: " + pointer + ": has no nearest colliding solution (cause \"unreachable\")", "p.html");
  rewrite("older.jsonl", [](json& e) { e.erase("nearest"); });
  expect_bad("view --instances i.json --results older.jsonl --instance " + id + " --method search --replan " +
                 std::to_string(k) + " --out p.html",
             "older.jsonl: " + pointer + ": has no nearest colliding solution (cause \"collision\"", "p.html");
  // A step the re-run never reached: the record and this build differ.
  rewrite("later.jsonl", [](json& e) { e["step"] = 1000; });
  expect_bad("view --instances i.json --results later.jsonl --instance " + id + " --method search --replan " +
                 std::to_string(k) + " --out p.html",
             "later.jsonl: " + pointer + "/step: is 1000, but the re-run executed", "p.html");
}

}  // namespace
// duet agreement: the ORP–motion agreement of a set, in its own scene or
// judged in another (a grasp grid finds every grasp five yaws find); bad
// input one line, exit 2.
TEST_F(Cli, AgreementCountsTheAccessiblePicksThatHaveAGrasp) {
  generate("i.json", 12, 4, 5);
  const Result own = duet("agreement --instances i.json");
  ASSERT_EQ(own.status, 0) << own.err;
  const nlohmann::json a = nlohmann::json::parse(own.out);
  EXPECT_EQ(a["instances"], 4);
  EXPECT_GT(a["accessible"].get<int>(), 0);
  EXPECT_LE(a["graspable"].get<int>(), a["accessible"].get<int>());
  EXPECT_DOUBLE_EQ(a["fraction"].get<double>(), a["graspable"].get<double>() / a["accessible"].get<double>());
  nlohmann::json scene = nlohmann::json::parse(slurp(path("i.json")))["scene"];
  scene["grasps"] = {{"yaw_step_deg", 10.0}, {"yaw_arc_deg", 60.0}, {"depth_step", 0.005}, {"depth_max", 0.009},
                     {"height_step", 0.025}, {"floor_clearance", 0.05}, {"top_clearance", 0.015}};
  write("grid.json", scene.dump());
  const Result grid = duet("agreement --instances i.json --scene grid.json");
  ASSERT_EQ(grid.status, 0) << grid.err;
  const nlohmann::json b = nlohmann::json::parse(grid.out);
  EXPECT_EQ(b["accessible"], a["accessible"]);
  EXPECT_GE(b["graspable"].get<int>(), a["graspable"].get<int>());
  expect_bad("agreement --instances i.json --scene three", "has 3 robots");
  expect_bad("agreement --instances missing.json", "missing.json");
}

}  // namespace duet
