// duet study: a regime study (DESIGN §12, §14).  A plan names axes over
// scene keys; each axis is varied alone around the plan's base scene (one
// factor at a time), crossed with N and the velocity scaling.  Per cell the
// command generates an instance set, runs every method on it (resumable,
// shardable like `duet run`, one progress line over the whole study), and
// then writes the regime report with analysis/regimes.py.
//
// The plan (format "duet.study-plan/1"; docs/formats.md):
//   {"format": "duet.study-plan/1", "scene": "paper", "objects": [12, 16, 20],
//    "velocity_scalings": [1.0], "methods": ["search", ...], "count": 1000,
//    "seed": 11, "motion": "none",
//    "axes": [{"name": "node separation", "key": "layout.node_separation",
//              "values": [0.25, 0.45, 0.6]},
//             {"name": "rule", "values": [{"label": "disc 0.06",
//              "set": {"tgraph": {"rule": "disc", "gripper_radius": 0.06, "margin": 0.005}}}]}]}
// A key is a dotted path into the scene's JSON ("objects.radius_max",
// "target_region.y_min", "tgraph"), or a layout key ("layout.node_separation",
// "layout.base_separation": planners/motion/layout.hpp).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "experiments/sweep_plan.hpp"
#include "planners/allocation/registry.hpp"

namespace duet {

inline constexpr const char* kStudyPlanFormat = "duet.study-plan/1";
inline constexpr const char* kStudyFormat = "duet.study/1";

struct StudyValue {
  std::string label;
  std::optional<double> x;  // where it sits on the axis (numbers); absent: categorical
  nlohmann::json set;       // dotted key -> JSON value
};

struct StudyAxis {
  std::string name;
  std::string key;  // the key of a numeric axis ("" when values set keys themselves)
  std::vector<StudyValue> values;
};

struct StudyPlan {
  std::string file;            // where it was read from (for messages)
  nlohmann::json source;       // as read
  std::string scene = "paper"; // preset or JSON file (relative to the plan's folder)
  std::vector<int> objects{12, 16, 20};
  std::vector<double> velocity_scalings{1.0};
  std::vector<std::string> methods = paper_methods();
  int count = 100;
  std::uint64_t seed = 1;
  std::string motion = "none";
  double time_limit_s = 200.0;
  std::vector<StudyAxis> axes;
};

/// Reads and checks a plan (InputError: file, JSON pointer, what is wrong).
StudyPlan read_study_plan(const std::string& path);

/// One scene of the study, shared by every axis value that makes it.
struct StudyCell {
  std::string id;    // a file name: <axis slug>-<value index>
  Scene scene;       // before the velocity scaling
  nlohmann::json set;  // what the first axis value that made it set
};

/// The plan's cells, in plan order, identical scenes merged; and for every
/// axis value the index of its cell.  Every scene is checked against the
/// physical limits (InputError naming the plan and the axis value).
struct StudyCells {
  std::vector<StudyCell> cells;
  std::vector<std::vector<std::size_t>> cell_of;  // [axis][value]
};
StudyCells resolve_study_cells(const StudyPlan& plan);

/// The scene with the plan's dotted keys set, then its layout keys applied
/// (InputError at `pointer` in `file` if a key or the resulting scene is bad).
Scene scene_with(const Scene& base, const nlohmann::json& set, const std::string& file, const std::string& pointer);

struct StudyOptions {
  std::string plan;
  std::string out;
  int workers = 2;
  bool resume = false;
  Shard shard;
  bool progress = true;
};

/// Runs the study; returns the exit status (0, or 1 when a run raised an
/// internal error or the report failed).
int run_study(const StudyOptions& options);

}  // namespace duet
