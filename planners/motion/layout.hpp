// The robots' layout, a scene key the paper leaves open (DESIGN §3, §14):
// two robots side by side in front of the shelf, their robot nodes and their
// bases symmetric about the shelf's centre line.  A layout is realised by
// moving the bases (and their place slots with them), moving the nodes,
// and recomputing the standby configurations and reach grids by IK
// (reachability.hpp); one that breaks DESIGN §3's physical limits is refused.
#pragma once

#include <optional>
#include <string>

#include "core/scene.hpp"

namespace duet {

struct Layout {
  double node_separation = 0.60;  // m between the two robot nodes (x = ±s/2)
  std::optional<double> base_separation;  // m between the bases; absent: keep them
};

/// The separations of a two-robot scene as it stands.
Layout layout_of(const Scene& scene);

/// The scene with the layout applied and calibrated (standby configurations
/// and reach grids of the given spacing).  Throws InputError naming `file`
/// and the pointer "/layout/..." when the scene has not two robots side by
/// side, or when the layout breaks a physical limit: a node in or behind the
/// shelf's front, a standby that has no collision-free IK solution strictly
/// inside the joint limits, standby arms that touch each other, place slots
/// on the shelf.
Scene apply_layout(const Scene& scene, const Layout& layout, const std::string& file, double spacing = 0.05);

}  // namespace duet
