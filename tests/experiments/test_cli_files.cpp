// What the duet tool reads and writes (core/file_rules.hpp; docs/decisions.md,
// "What is read", "What is written"): no command replaces one of its inputs,
// a device, a folder or a results file; only regular files of bounded size are
// read; every refusal is one line, exit status 2, and every file left as it
// was, byte for byte.  One case per defect an audit found, then a sweep over
// every subcommand's file flags and every kind of bad path.
#include <sys/stat.h>

#include "tests/experiments/cli_fixture.hpp"

namespace duet {
namespace {

using namespace cli_test;

// A folder with a small world: an instance set, a results file with motion
// (and its trajectories), a study plan, a duration model, a scene.
class CliFiles : public Cli {
 protected:
  void SetUp() override {
    Cli::SetUp();
    generate("i.json", 12, 2, 5);
    ASSERT_EQ(duet("run --instances i.json --methods search --no-progress --trajectories traj --out r.jsonl").status, 0);
    traj = "traj/" + first_id() + "__search.json";
    ASSERT_TRUE(fs::is_regular_file(path(traj)));
    write("plan.json", R"({"format": "duet.study-plan/1", "objects": [12], "count": 2, "seed": 3, "motion": "none",
                           "axes": [{"name": "nodes", "key": "layout.node_separation", "values": [0.5]}]})");
    fs::copy_file(fs::path(DUET_SOURCE_DIR) / "paper_results/beyond/duration-model.json", path("model.json"));
    ASSERT_EQ(duet("calibrate --scene paper --out scene.json").status, 0);
    ::mkfifo(path("fifo").c_str(), 0644);
    fs::create_symlink("/dev/null", path("null"));
    fs::create_symlink("/proc/self/fd/1", path("stdout"));
    fs::create_symlink(path("i.json"), path("link-to-i.json"));
    fs::create_directories(path("folder"));
  }
  std::string first_id() {
    return json::parse(slurp(path("i.json")))["instances"][0]["id"].get<std::string>();
  }
  // Refused: exit 2, one line naming `words`, every file as it was.
  void refused(const std::string& args, const std::string& words) {
    const auto before = contents();
    const std::set<std::string> names = listing();
    const Result r = duet(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(words), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(listing(), names) << args;
    EXPECT_TRUE(contents() == before) << args << ": a file changed";
    struct stat st {};
    EXPECT_EQ(::stat("/dev/null", &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode)) << args << ": /dev/null is no longer a device";
  }
  std::string traj;
};

// One case per defect of the audit: each was accepted (exit 0 with data lost,
// or exit 1, or a hang) before the file rules.
TEST_F(CliFiles, EveryAuditedDefectIsOneLineAndChangesNothing) {
  const std::string id = first_id();
  // An --out that is one of the command's own inputs.
  refused("durations --results r.jsonl --instances i.json --model model.json --out r.jsonl", "is the command's input");
  refused("view --instances i.json --results r.jsonl --instance " + id + " --method search --out r.jsonl",
          "is the command's input");
  refused("view --trajectory " + traj + " --out " + traj, "is the command's input");
  refused("show --instances i.json --out i.json", "is the command's input");
  refused("show --instances i.json --out link-to-i.json", "is the command's input");  // the same file through a symlink
  // Plain overwrites of a results file by another kind of output.
  refused("generate --objects 12 --count 1 --seed 9 --out r.jsonl", "is a results file");
  refused("calibrate --scene paper --out r.jsonl", "is a results file");
  // A device node where a file goes (a symlink to /dev/null here, so that a
  // failing case replaces the link, never the device), a FIFO, a folder.
  refused("show --instances i.json --out null", "is a device");
  refused("show --instances i.json --out fifo", "is a FIFO");
  refused("show --instances i.json --out stdout", "is a symbolic link");  // a link to /proc/self/fd/1, as /dev/stdout is
  refused("generate --objects 12 --count 1 --seed 9 --out folder", "is a folder");
  // Inputs that are not regular files: read until memory runs out before.
  refused("run --instances /dev/zero --motion none --out o.jsonl", "is a device");
  refused("study --plan /dev/zero --out s", "is a device");
  refused("view --trajectory /dev/zero --out v.html", "is a device");
  refused("durations --results r.jsonl --instances i.json --model /dev/zero --out m.json", "is a device");
  refused("merge --check /dev/zero", "is a device");
  refused("run --instances folder --motion none --out o.jsonl", "is a folder");
  // A trajectory with more objects than the compiled maximum (bitset::test threw).
  json t = json::parse(slurp(path(traj)));
  for (int k = static_cast<int>(t["objects"].size()); k < 129; ++k)
    t["objects"].push_back({{"id", k}, {"x", 0.0}, {"y", 0.3}, {"r", 0.03}, {"h", 0.15}});
  write("big.json", t.dump());
  refused("view --trajectory big.json --out v.html", "objects");
  // A sample joint of 1e308 became null in the page.
  json j = json::parse(slurp(path(traj)));
  j["steps"][0]["samples"][1][1] = 1e308;
  write("huge.json", j.dump());
  refused("view --trajectory huge.json --out v.html", "not a joint angle");
  // A folder where a trajectory file goes (recorded as an internal error before).
  fs::create_directories(path("traj2/" + id + "__search.json"));
  refused("run --instances i.json --methods search --no-progress --trajectories traj2 --out o.jsonl", "is a folder");
  // Study plans: a 300-character axis name, a spacing that hangs, labels alike, an unwritable out.
  json plan = json::parse(slurp(path("plan.json")));
  json p = plan;
  p["axes"][0]["name"] = std::string(300, 'a');
  write("p1.json", p.dump());
  refused("study --plan p1.json --out s", "too long");
  p = plan;
  p["axes"][0] = {{"name", "spacing"}, {"key", "workspace.spacing"}, {"values", {0.0005}}};
  write("p2.json", p.dump());
  refused("study --plan p2.json --out s", "from 0.01 to 0.5");
  p = plan;
  p["velocity_scalings"] = {0.1, 0.1000001};
  write("p3.json", p.dump());
  refused("study --plan p3.json --out s", "labelled v0.1");
  refused("study --plan plan.json --out i.json/sub", "cannot be written");
  p = plan;
  p["count"] = 1000000;
  p["objects"] = {128};
  write("p4.json", p.dump());
  refused("study --plan p4.json --out s", "more than an instances file may be");
  // Parameters: a repeated --param, --planner outside the registry.
  refused("run --instances i.json --methods makespan --motion none --param makespan.node_limit=10 "
          "--param makespan.node_limit=20 --out o.jsonl",
          "set the same parameter");
  refused("run --instances i.json --planner '' --out o.jsonl", "unknown motion planner");
  refused("run --instances i.json --planner none --out o.jsonl", "unknown motion planner");
  // Duration models outside MAKESPAN's declared ranges.
  for (const auto& [key, value] : std::vector<std::pair<std::string, double>>{
           {"velocity_exponent", 5}, {"velocity_exponent", -1}, {"velocity_exponent", 1e300}, {"overlap_s", 1e300}}) {
    json m = json::parse(slurp(path("model.json")));
    m[key] = value;
    write("bad-model.json", m.dump());
    refused("durations --results r.jsonl --instances i.json --model bad-model.json --out m.json", "must lie in");
  }
  // duet report: one line.
  write("bad.jsonl", "{\"x\": 1}\n");
  refused("report --out rep bad.jsonl", "format");
}

// merge --check says an empty or header-cut shard is unfinished (exit 1), as
// run --resume treats it, instead of calling it bad input.
TEST_F(CliFiles, MergeCheckCallsAnEmptyOrCutShardUnfinished) {
  ASSERT_EQ(duet("run --instances i.json --motion none --shard 0/2 --no-progress --out s0.jsonl").status, 0);
  write("s1.jsonl", "");
  Result r = duet("merge --check s0.jsonl s1.jsonl");
  EXPECT_EQ(r.status, 1) << r.err << r.out;
  EXPECT_NE(r.out.find("s1.jsonl: no header yet: unfinished"), std::string::npos) << r.out;
  write("s1.jsonl", "{\"format\":\"duet.res");
  r = duet("merge --check s0.jsonl s1.jsonl");
  EXPECT_EQ(r.status, 1) << r.err << r.out;
  EXPECT_NE(r.out.find("s1.jsonl: no header yet: unfinished"), std::string::npos) << r.out;
  r = duet("merge --check s1.jsonl");
  EXPECT_EQ(r.status, 1) << r.err << r.out;
}

// Every subcommand, every file flag, every kind of bad path: the same answer.
TEST_F(CliFiles, EveryOutputFlagRefusesEveryBadPath) {
  const std::string id = first_id();
  struct Output {
    std::string command;  // with {} where the output path goes
    std::string input;    // one of its inputs
  };
  const std::vector<Output> outputs{
      {"generate --scene scene.json --objects 12 --count 1 --seed 9 --out {}", "scene.json"},
      {"run --instances i.json --motion none --out {}", "i.json"},
      {"show --instances i.json --out {}", "i.json"},
      {"view --trajectory " + traj + " --out {}", traj},
      {"view --instances i.json --results r.jsonl --instance " + id + " --method search --out {}", "r.jsonl"},
      {"durations --results r.jsonl --instances i.json --model model.json --out {}", "model.json"},
      {"calibrate --scene scene.json --out {}", "scene.json"},
      {"merge r.jsonl --out {}", "r.jsonl"},
  };
  const std::vector<Output> folders{
      {"report --out {} r.jsonl", "r.jsonl"},
      {"study --plan plan.json --out {}", "plan.json"},
      {"reproduce --scene scene.json --count 1 --motion none --out {}", "scene.json"},
      {"run --instances i.json --no-progress --trajectories {} --out o.jsonl", "i.json"},
  };
  const auto with = [](std::string command, const std::string& path) {
    return command.replace(command.find("{}"), 2, path);
  };
  int links = 0;
  for (const Output& o : outputs) {
    refused(with(o.command, o.input), "is the command's input");
    const std::string link = "link-" + std::to_string(links++);  // the input through a symlink
    fs::create_symlink(path(o.input), path(link));
    refused(with(o.command, link), "is the command's input");
    refused(with(o.command, "null"), "is a device");
    refused(with(o.command, "fifo"), "is a FIFO");
    refused(with(o.command, "folder"), "is a folder");
    refused(with(o.command, "missing/out.json"), "does not exist");
    if (o.command.rfind("run ", 0) != 0 && o.command.rfind("merge ", 0) != 0)
      refused(with(o.command, "r.jsonl"), "");  // a results file, never replaced by another kind
  }
  for (const Output& o : folders) {
    refused(with(o.command, o.input), "is not a folder");
    refused(with(o.command, "null"), "is not a folder");
    refused(with(o.command, "fifo"), "is not a folder");
    refused(with(o.command, "i.json/sub"), "cannot be written");
  }
  // Every file input: a device, a FIFO, a folder, a missing file.
  const std::vector<std::string> inputs{
      "run --instances {} --motion none --out o.jsonl",
      "show --instances {} --out o.svg",
      "view --trajectory {} --out o.html",
      "study --plan {} --out s",
      "durations --results r.jsonl --instances i.json --model {} --out m.json",
      "durations --results {} --instances i.json --out m.json",
      "merge --check {}",
      "report --out rep {}",
      "generate --scene {} --objects 12 --count 1 --seed 9 --out o.json",
  };
  for (const std::string& command : inputs)
    for (const char* bad : {"/dev/zero", "fifo", "folder", "missing.json"}) refused(with(command, bad), "");
}

}  // namespace
}  // namespace duet
