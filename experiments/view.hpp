// duet view (DESIGN §12): one run as a self-contained 3-D page that plays
// every arm, the shelf and the objects through every step, with a timeline.
//
// The page is one HTML file that works offline from file://: three.js
// (Debian's libjs-three, r111) and its OrbitControls are embedded at build
// time with the viewer (experiments/view/), and the run's data is a
// duet.view/1 JSON block in the page: the trajectory file's scene, objects
// and timed steps, the Panda's DH table and collision geometry (core/panda),
// the place tables, and each robot's T-graph and plan in the initial state.
// The page computes forward kinematics itself; tests/browser compares it with
// core/panda in headless Chromium.
//
// With --replan K the page shows a failed pick instead (a still scene): entry
// K of the run's replan_log, the scene before the replan's step, the failing
// arm at the entry's nearest colliding IK solution with the piece and what it
// touches highlighted, the caption and the most frequent contacts.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <string>

#include "experiments/results_file.hpp"

namespace duet {

struct ViewOptions {
  std::string trajectory;  // a duet.trajectory/2 file, or:
  std::string instances, results, instance, method;  // re-run this run of a results file with trajectories
  std::optional<int> replan;  // with the re-run: show this entry of the run's replan_log (a failed pick)
  std::string out;
};

/// The page's data from a trajectory file's JSON (`file` names it in errors):
/// InputError (file, JSON pointer, what is wrong) for a malformed one.
nlohmann::json view_data(const nlohmann::json& trajectory, const std::string& file);

/// The page's data of a failed pick (duet view --replan): `data` (view_data
/// of the run) cut to the steps executed before the replan's step, with the
/// entry's robot at its nearest colliding IK solution, what it touches, and a
/// caption.  `file` and `pointer` (the entry's, e.g. "/line/3/replan_log/1")
/// name it in InputErrors: no nearest solution, a step the run never reached.
nlohmann::json failed_pick_data(nlohmann::json data, const ReplanEntry& entry, int index, const std::string& file,
                                const std::string& pointer);

/// InputError unless entry `index` of the record's replan_log exists and has
/// a nearest colliding solution to show (`pointer`: the record's, "/line/3").
const ReplanEntry& failed_pick_entry(const RunRecord& record, int index, const std::string& file,
                                     const std::string& pointer);

/// The whole page for that data.
std::string render_view_page(const nlohmann::json& data);

/// Makes the trajectory (reads it, or re-runs the run) and writes the page
/// atomically.  Returns a line to print when the re-run differs from its
/// record (a different build), else "".
std::string write_view_page(const ViewOptions& options);

/// Re-runs one run of a results file (its header's parameters) and returns
/// its trajectory JSON; `difference`, if given, receives where the re-run's
/// record differs from the stored one (timing fields aside), or "".
/// `check`, if given, sees the stored run before the re-run (and may refuse it).
nlohmann::json rerun_trajectory(const std::string& instances, const std::string& results, const std::string& instance,
                                const std::string& method, std::string* difference = nullptr,
                                const std::function<void(const ResultsLine&)>& check = {});

}  // namespace duet
