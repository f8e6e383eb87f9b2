// The robots' layout, a scene key the paper leaves open (DESIGN §3, §14):
// two robots side by side in front of the shelf, their robot nodes and their
// bases symmetric about the shelf's centre line, the bases at one height and
// one distance in front of the opening.  A layout is realised by
// moving the bases (and their place slots with them), moving the nodes,
// and recomputing the standby configurations and reach grids by IK
// (reachability.hpp); one that breaks DESIGN §3's physical limits is refused.
#pragma once

#include <optional>
#include <string>

#include "core/scene.hpp"

namespace duet {

/// The least distance of a base in front of the shelf's opening: link0's
/// capsule (radius 0.06 m about a point 0.075 m behind the base) clear of the
/// shelf's front by a few centimetres.
inline constexpr double kMinBaseDepth = 0.10;  // m

struct Layout {
  double node_separation = 0.60;  // m between the two robot nodes (x = ±s/2)
  std::optional<double> base_separation;  // m between the bases; absent: keep them
  /// Height of the bases' mounting plane above the shelf floor (m; negative:
  /// below it) and their distance in front of the shelf's opening (m): where
  /// a Panda reaches the shelf from.  Absent: keep them.  The place slots move
  /// with their base in depth, not in height (their table's top stays level
  /// with the shelf floor).
  std::optional<double> base_height;
  std::optional<double> base_depth;
};

/// The separations of a two-robot scene as it stands.
Layout layout_of(const Scene& scene);

/// The scene with the layout applied and calibrated (standby configurations
/// and reach grids of the given spacing).  Throws InputError naming `file`
/// and the pointer "/layout/..." when the scene has not two robots side by
/// side, or when the layout breaks a physical limit: a node in or behind the
/// shelf's front, a base closer than kMinBaseDepth to the opening, a standby that has no collision-free IK solution strictly
/// inside the joint limits, standby arms that touch each other, place slots
/// on the shelf.
Scene apply_layout(const Scene& scene, const Layout& layout, const std::string& file, double spacing = 0.05);

}  // namespace duet
