#include "experiments/trajectory.hpp"

#include "core/json_io.hpp"

namespace duet {

using nlohmann::json;

json trajectory_to_json(const RunRecord& r, const Scene& scene, const Instance& instance) {
  const int robot_count = scene.robot_count();
  json steps = json::array();
  for (std::size_t s = 0; s < r.motions.size(); ++s) {
    const StepMotion& m = r.motions[s];
    json actions = json::array(), moving = json::array(), carrying = json::object();
    for (std::size_t k = 0; k < m.actions.size(); ++k) {
      const Action& a = m.actions[k];
      json action = {{"robot", a.robot}, {"action", action_name(a.kind)}, {"object", a.object}};
      if (a.kind == ActionKind::standby_carrying || a.kind == ActionKind::standby_empty)
        action["carrying"] = a.kind == ActionKind::standby_carrying;
      if (a.kind == ActionKind::place) action["slot"] = m.slots[k];
      // Scenes that sample grasps (DESIGN §8): how the pick holds its object.
      if (a.kind == ActionKind::pick && scene.grasps && k < m.holds.size() && m.holds[k])
        action["grasp"] = {{"height", m.holds[k]->height}, {"depth", m.holds[k]->depth}};
      actions.push_back(action);
      moving.push_back(a.robot);
    }
    for (int robot = 1; robot <= robot_count; ++robot) {
      const int c = m.carrying[robot];
      carrying[std::to_string(robot)] = c >= 0 ? json(c) : json(nullptr);
    }
    steps.push_back({{"step", s}, {"actions", actions}, {"moving", moving}, {"objects_present", m.present},
                     {"carrying", carrying}, {"duration_s", m.duration_s}, {"samples", m.samples}});
    // Coordinated scenes: each moving arm's own duration and start delay (DESIGN §8).
    if (r.coordinated && s < r.step_arms.size()) {
      json arms = json::array();
      for (const ArmTiming& a : r.step_arms[s].arms)
        arms.push_back({{"robot", a.robot}, {"duration_s", a.duration_s}, {"delay_s", a.delay_s}});
      steps.back()["arms"] = arms;
      steps.back()["sequential"] = r.step_arms[s].sequential;
    }
  }
  const json inst = instance_to_json(instance);
  std::string layout = "[t (s, from the step's start)";
  for (int robot = 1; robot <= robot_count; ++robot)
    layout += ", robot " + std::to_string(robot) + " q1..q" + std::to_string(kJoints);
  layout += "], at most 10 ms apart";
  json out = {{"format", "duet.trajectory/2"}, {"instance", r.instance}, {"method", r.method}, {"success", r.success},
              {"timed", true}, {"scene", scene_to_json(scene)}, {"objects", inst["objects"]}, {"target", instance.target},
              {"sample", layout},
              {"steps", steps}};
  if (r.makespan_s) out["makespan_s"] = *r.makespan_s;
  return out;
}

}  // namespace duet
