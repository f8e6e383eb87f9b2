// MAKESPAN (beyond the paper; docs/beyond.md): allocation on the
// objective itself.  A* over SEARCH's tree (allocation_tree.hpp) whose cost
// is the MMAS makespan (DESIGN §7, §9) of the executed and allocated tasks,
// each action timed by the duration model (sequencing/duration_model.hpp),
// whose coefficients are declared parameters (the defaults: the committed
// fit, paper_results/beyond/duration-model.json).
//
// The heuristic is admissible.  After the last allocated task's carrying
// standby at step s only its place and empty standby (steps s+1, s+2) exist.
// The remaining m tasks' picks and carrying standbys, then the last one's
// place and empty standby, lie in 2m + 2 strictly increasing steps after s,
// so all but the first two are new steps, each at least as long as its
// action's shortest motion over the robots plus its gripper actuation (the
// overlap of arms that move together only adds to a step).
#include <algorithm>
#include <limits>
#include <stdexcept>

#include "planners/allocation/allocation_tree.hpp"
#include "planners/allocation/registry.hpp"
#include "planners/sequencing/duration_model.hpp"

namespace duet {
namespace {

// The fit of paper_results/beyond/duration-model.json (`duet durations`):
// per action kind (constant s, s per metre, s per radian) at velocity
// scaling 1, the overlap per arm beyond the first, the velocity exponent.
constexpr double kDefaults[4][3] = {
    {0.90298327808252832, 2.4909539392068929, -1.0238738994061474},  // pick
    {1.3405607297760227, 3.275782626300384, -1.9603795332956662},  // carrying standby
    {2.8904442743790146, -16.439670867658645, 7.375130297760248},  // place
    {-0.28006452114129671, 4.6956585660998451, -1.1424570721928009},  // empty standby
};
constexpr double kDefaultExponent = 0.81;  // velocity_scaling^-α
constexpr double kDefaultOverlap = 0.0;  // s per arm beyond the first in a step (fitted at 0: not below)
constexpr const char* kKindParameter[4] = {"pick", "carry", "place", "empty"};

struct MakespanLabel {
  MakespanEstimate estimate;
  double f = 0.0;  // estimate + heuristic
  double priority() const { return f; }
};

class MakespanAllocator final : public Allocator {
 public:
  MakespanAllocator(DurationModel model, std::size_t node_limit) : model_(model), node_limit_(node_limit) {}

  Decision decide(const AllocationState& state) override {
    if (!state.scene || !state.instance) throw std::logic_error("makespan: the allocation state has no scene or instance");
    const ActionDurations d(model_, *state.scene, *state.instance);
    // Per object, the least a new pick step and a new carrying-standby step last;
    // the least a new place step and a new empty-standby step last.
    const int robots = state.robot_count();
    std::vector<double> least_pick(static_cast<std::size_t>(state.instance->object_count()));
    std::vector<double> least_carry(least_pick.size());
    double least_place = std::numeric_limits<double>::infinity(), least_empty = least_place;
    for (std::size_t o = 0; o < least_pick.size(); ++o) {
      least_pick[o] = least_carry[o] = std::numeric_limits<double>::infinity();
      for (int j = 1; j <= robots; ++j) {
        least_pick[o] = std::min(least_pick[o], d.pick_s(j, static_cast<int>(o)) + d.close_s());
        least_carry[o] = std::min(least_carry[o], d.carry_s(j, static_cast<int>(o)));
      }
    }
    for (int j = 1; j <= robots; ++j)
      for (int slot = 0; slot < static_cast<int>(state.scene->robot(j).place_slots.size()); ++slot) {
        least_place = std::min(least_place, d.place_s(j, slot) + d.open_s());
        least_empty = std::min(least_empty, d.empty_s(j, slot));
      }
    const auto heuristic = [&](const Plan& plan, int done) {
      const int m = static_cast<int>(plan.objects.size()) - done;
      if (m <= 0) return 0.0;
      double h = least_place + least_empty;
      for (int i = done + 1; i < static_cast<int>(plan.objects.size()); ++i) {
        const auto o = static_cast<std::size_t>(plan.objects[static_cast<std::size_t>(i)]);
        h += least_pick[o] + least_carry[o];
      }
      return h;
    };

    MakespanLabel root{MakespanEstimate(robots), 0.0};
    for (const Task& t : state.executed) root.estimate.add(t, d);
    root.f = root.estimate.makespan_s();
    return search_allocation_tree(
        state, std::move(root),
        [&](const MakespanLabel& parent, const TreePosition& at) {
          MakespanLabel child = parent;
          if (at.task) child.estimate.add(*at.task, d);
          child.f = child.estimate.makespan_s() + heuristic(*at.plan, at.done);
          return child;
        },
        node_limit_);
  }

 private:
  DurationModel model_;
  std::size_t node_limit_;
};

}  // namespace

std::vector<ParameterSpec> makespan_parameters() {
  std::vector<ParameterSpec> specs{node_limit_parameter()};
  const char* units[3] = {"_s", "_per_m", "_per_rad"};
  const char* meaning[3] = {"constant (s)", "seconds per metre from the standby tool point",
                            "seconds per radian of turn about the base"};
  for (int k = 0; k < 4; ++k)
    for (int c = 0; c < 3; ++c)
      specs.push_back({std::string(kKindParameter[k]) + units[c], ParameterType::real, kDefaults[k][c], -1000.0, 1000.0,
                       std::string("duration model, ") + kKindParameter[k] + " motion at velocity scaling 1: " +
                           meaning[c]});
  specs.push_back({"overlap_s", ParameterType::real, kDefaultOverlap, 0.0, 1000.0,  // >= 0: the heuristic's admissibility
                   "duration model: seconds a step's motion gains per arm beyond the first, at velocity scaling 1"});
  specs.push_back({"velocity_exponent", ParameterType::real, kDefaultExponent, 0.0, 2.0,
                   "duration model: motions last velocity_scaling^-exponent times as long as at scaling 1"});
  return specs;
}

std::vector<std::pair<std::string, double>> makespan_model_values(const DurationModel& model) {
  std::vector<std::pair<std::string, double>> out;
  for (std::size_t k = 0; k < 4; ++k) {
    const DurationModel::Line& l = model.lines[k];
    const std::string key = kKindParameter[k];
    out.insert(out.end(), {{key + "_s", l.constant_s}, {key + "_per_m", l.per_metre_s}, {key + "_per_rad", l.per_radian_s}});
  }
  out.insert(out.end(), {{"overlap_s", model.overlap_s}, {"velocity_exponent", model.velocity_exponent}});
  return out;
}

DurationModel makespan_duration_model(const ParameterValues& parameters) {
  DurationModel model;
  for (int k = 0; k < 4; ++k) {
    const std::string key = kKindParameter[k];
    model.lines[static_cast<std::size_t>(k)] = DurationModel::Line{
        parameters.real(key + "_s"), parameters.real(key + "_per_m"), parameters.real(key + "_per_rad")};
  }
  model.overlap_s = parameters.real("overlap_s");
  model.velocity_exponent = parameters.real("velocity_exponent");
  return model;
}

std::unique_ptr<Allocator> make_makespan(std::uint64_t, const ParameterValues& parameters) {
  return std::make_unique<MakespanAllocator>(makespan_duration_model(parameters),
                                             static_cast<std::size_t>(parameters.integer("node_limit")));
}

}  // namespace duet
