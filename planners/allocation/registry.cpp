#include "planners/allocation/registry.hpp"

namespace duet {

// Every method, in the paper's column order: name, label, offline, description.
// A new method is one file in this folder defining make_<name>(std::uint64_t),
// plus one X(...) line here, which also declares its factory.
#define DUET_ALLOCATORS(X)                                                                         \
  X(search, "SEARCH", true, "uniform-cost search maximizing switches (paper §IV-B1)")              \
  X(greedy, "GREEDY", false, "online: switch robots whenever the other can access (paper §IV-B2)") \
  X(distance, "DISTANCE", false, "online: the closer robot that can access (paper §V)")            \
  X(random, "RANDOM", false, "online: a random robot that can access (paper §V)")

#define DUET_DECLARE_FACTORY(name, label, offline, description) std::unique_ptr<Allocator> make_##name(std::uint64_t run_seed);
DUET_ALLOCATORS(DUET_DECLARE_FACTORY)

const std::vector<AllocatorInfo>& allocator_registry() {
#define DUET_ENTRY(name, label, offline, description) {#name, label, offline, description, make_##name},
  static const std::vector<AllocatorInfo> registry{DUET_ALLOCATORS(DUET_ENTRY)};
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
