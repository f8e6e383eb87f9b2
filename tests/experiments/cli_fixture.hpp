// The fixture of the duet tool's tests (test_cli*.cpp): each test in its own
// folder, the tool run as a user runs it, what it printed and left behind.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "core/json_io.hpp"
#include "core/sampler.hpp"
#include "planners/pipeline/run_record.hpp"
#include "tests/physical_scene.hpp"

namespace duet {
namespace cli_test {

namespace fs = std::filesystem;
using nlohmann::json;

// Runs with motion compared byte for byte: the planner's wall-clock safety
// net lifted, so that only its iteration budget decides (a loaded machine or a
// sanitizer build could otherwise stop a query early, DESIGN §10).
constexpr const char* kUntimed = "--param rrtconnect.time_limit_s=1000000000";

struct Result {
  int status = -1;
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("duet-cli-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result duet(const std::string& args) {
    const std::string cmd = "cd '" + dir_.string() + "' && '" DUET_BINARY "' " + args + " >stdout.txt 2>stderr.txt";
    const int raw = std::system(cmd.c_str());
    Result r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = slurp(dir_ / "stdout.txt");
    r.err = slurp(dir_ / "stderr.txt");
    return r;
  }
  fs::path path(const std::string& name) const { return dir_ / name; }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(path(name), std::ios::binary) << text;
  }
  // Every regular file under the test's folder with its bytes (symlinks not
  // followed), but the captured stdout and stderr: what a refused command must leave as it was.
  std::map<std::string, std::string> contents() const {
    std::map<std::string, std::string> files;
    for (auto it = fs::recursive_directory_iterator(dir_); it != fs::recursive_directory_iterator(); ++it) {
      const std::string name = it->path().lexically_relative(dir_).string();
      if (name != "stdout.txt" && name != "stderr.txt" && fs::is_regular_file(fs::symlink_status(it->path())))
        files[name] = slurp(it->path());
    }
    return files;
  }
  // Every path under the test's folder (symlinks not followed), but the
  // captured stdout and stderr.
  std::set<std::string> listing() const {
    std::set<std::string> names;
    for (auto it = fs::recursive_directory_iterator(dir_); it != fs::recursive_directory_iterator(); ++it) {
      const std::string name = it->path().lexically_relative(dir_).string();
      if (name != "stdout.txt" && name != "stderr.txt") names.insert(name);
    }
    return names;
  }
  // Exit 2, one line naming `words`, no file `out` (or its temporary file)
  // left behind, and nothing else written in the test's folder either.
  void expect_bad(const std::string& args, const std::string& words, const std::string& out = "out.jsonl") {
    const std::set<std::string> before = listing();
    const Result r = duet(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("duet: error: ", 0), 0u) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(words), std::string::npos) << args << "\n" << r.err;
    if (!before.count(out)) {
      EXPECT_FALSE(fs::exists(fs::symlink_status(path(out)))) << args;
    }
    EXPECT_EQ(listing(), before) << args;
  }
  // An instance set drawn in-process from physical_paper_scene(), so that it
  // loads whatever the preset's standby (see tests/physical_scene.hpp).
  void write_instances(const std::string& name, int objects, int count, int seed = 1) {
    write(name, dump_pretty(instances_to_json(generate_instances(physical_paper_scene(), objects, count,
                                                                 static_cast<std::uint64_t>(seed)))));
  }
  void generate(const std::string& name, int objects, int count, int seed = 1) {
    ASSERT_EQ(duet("generate --scene paper --objects " + std::to_string(objects) + " --count " +
                   std::to_string(count) + " --seed " + std::to_string(seed) + " --out " + name)
                  .status,
              0);
  }
  // The records of a results file with timing fields and host/date removed.
  std::vector<std::string> comparable(const std::string& name) {
    std::vector<std::string> lines;
    std::istringstream in(slurp(path(name)));
    std::string line;
    while (std::getline(in, line)) {
      json j = without_timing(json::parse(line));
      if (j.contains("header")) {
        j["header"].erase("host");
        j["header"].erase("date");
      }
      lines.push_back(j.dump());
    }
    return lines;
  }

  fs::path dir_;
};

}  // namespace cli_test
}  // namespace duet
