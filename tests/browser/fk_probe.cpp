// The C++ forward kinematics for the browser test (test_view_page.py): reads
// {"scene": SCENE, "arms": [{"robot": r, "q": [7]}, ...]} on stdin and
// prints, per arm, the world frames of core/panda's link_frames (link0..7,
// flange, hand, TCP) as [{"R": row-major 3x3, "p": [3]}, ...].
#include <iostream>
#include <iterator>

#include "core/json_io.hpp"
#include "core/panda.hpp"

int main() {
  using nlohmann::json;
  try {
    const json in = json::parse(std::string(std::istreambuf_iterator<char>(std::cin), {}));
    const duet::Scene scene = duet::scene_from_json(duet::JsonCursor(in.at("scene"), "stdin", "/scene"));
    json out = json::array();
    for (const json& arm : in.at("arms")) {
      const duet::JointVector q = arm.at("q").get<duet::JointVector>();
      const Eigen::Isometry3d base = duet::panda::base_in_world(scene.robot(arm.at("robot").get<int>()));
      json frames = json::array();
      for (const Eigen::Isometry3d& f : duet::panda::link_frames(q.data())) {
        const Eigen::Isometry3d w = base * f;
        json r = json::array();
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) r.push_back(w.linear()(i, j));
        frames.push_back({{"R", r}, {"p", {w.translation().x(), w.translation().y(), w.translation().z()}}});
      }
      out.push_back(frames);
    }
    std::cout << out.dump() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "fk_probe: " << e.what() << "\n";
    return 2;
  }
}
