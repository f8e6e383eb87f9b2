#include "planners/allocation/registry.hpp"

namespace duet {

const std::vector<AllocatorInfo>& allocator_registry() {
  static const std::vector<AllocatorInfo> registry{
      {"search", "SEARCH", true, "uniform-cost search maximizing switches (paper §IV-B1)", make_search},
      {"greedy", "GREEDY", false, "online: switch robots whenever the other can access (paper §IV-B2)", make_greedy},
      {"distance", "DISTANCE", false, "online: the closer robot that can access (paper §V)", make_distance},
      {"random", "RANDOM", false, "online: a random robot that can access (paper §V)", make_random},
  };
  return registry;
}

const AllocatorInfo* find_allocator(std::string_view name) {
  for (const AllocatorInfo& info : allocator_registry())
    if (info.name == name) return &info;
  return nullptr;
}

std::string allocator_names() {
  std::string names;
  for (const AllocatorInfo& info : allocator_registry()) names += (names.empty() ? "" : ", ") + info.name;
  return names;
}

}  // namespace duet
