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
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace duet {

struct ViewOptions {
  std::string trajectory;  // a duet.trajectory/2 file, or:
  std::string instances, results, instance, method;  // re-run this run of a results file with trajectories
  std::string out;
};

/// The page's data from a trajectory file's JSON (`file` names it in errors):
/// InputError (file, JSON pointer, what is wrong) for a malformed one.
nlohmann::json view_data(const nlohmann::json& trajectory, const std::string& file);

/// The whole page for that data.
std::string render_view_page(const nlohmann::json& data);

/// Makes the trajectory (reads it, or re-runs the run) and writes the page
/// atomically.  Returns a line to print when the re-run differs from its
/// record (a different build), else "".
std::string write_view_page(const ViewOptions& options);

/// Re-runs one run of a results file (its header's parameters) and returns
/// its trajectory JSON; `difference`, if given, receives where the re-run's
/// record differs from the stored one (timing fields aside), or "".
nlohmann::json rerun_trajectory(const std::string& instances, const std::string& results, const std::string& instance,
                                const std::string& method, std::string* difference = nullptr);

}  // namespace duet
