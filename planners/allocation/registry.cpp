#include "planners/allocation/registry.hpp"

#include "planners/named_registry.hpp"

namespace duet {

// Every method, in the paper's column order: name, label, offline, description.
// A new method is one file in this folder defining <name>_parameters() and
// make_<name>(std::uint64_t, const ParameterValues&), plus one X(...) line
// here, which also declares both.
#define DUET_ALLOCATORS(X)                                                                         \
  X(search, "SEARCH", true, "uniform-cost search maximizing switches (paper §IV-B1)")              \
  X(greedy, "GREEDY", false, "online: switch robots whenever the other can access (paper §IV-B2)") \
  X(distance, "DISTANCE", false, "online: the closer robot that can access (paper §V)")            \
  X(random, "RANDOM", false, "online: a random robot that can access (paper §V)")

#define DUET_DECLARE_FACTORY(name, label, offline, description) \
  std::vector<ParameterSpec> name##_parameters();               \
  std::unique_ptr<Allocator> make_##name(std::uint64_t run_seed, const ParameterValues& parameters);
DUET_ALLOCATORS(DUET_DECLARE_FACTORY)

const std::vector<AllocatorInfo>& allocator_registry() {
#define DUET_ENTRY(name, label, offline, description) \
  {{#name, label, description, name##_parameters()}, offline, make_##name},
  static const std::vector<AllocatorInfo> registry{DUET_ALLOCATORS(DUET_ENTRY)};
  return registry;
}

const AllocatorInfo* find_allocator(std::string_view name) { return find_named(allocator_registry(), name); }

std::string allocator_names() { return joined_names(allocator_registry()); }

ParameterValues allocator_parameters(const AllocatorInfo& info) { return ParameterValues(info.parameters); }

}  // namespace duet
