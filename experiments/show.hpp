// duet show: an instance, each robot's T-graph and plan, and one method's
// allocation and MMAS steps, drawn as SVG (robot 1 red, robot 2 blue, as in
// the paper's figures).
#pragma once

#include <string>

#include "core/instance.hpp"
#include "planners/pipeline/run_record.hpp"

namespace duet {

struct ShowOptions {
  std::string instances_path;
  std::string instance;  // id or index; empty: the first
  std::string method = "search";
  std::string out;
};

/// The SVG document for one instance and one run of a method on it.
std::string render_show_svg(const Scene& scene, const Instance& instance, const RunRecord& run);

/// Loads, runs at task level, renders and writes atomically.
void write_show_svg(const ShowOptions& options);

}  // namespace duet
