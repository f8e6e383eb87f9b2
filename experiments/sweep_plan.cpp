#include "experiments/sweep_plan.hpp"

#include "core/json_io.hpp"

namespace duet {

Shard parse_shard(const std::string& text) {
  Shard shard;
  const std::size_t slash = text.find('/');
  const auto number = [&](const std::string& part, int& value) {
    if (part.empty() || part.size() > 6 || part.find_first_not_of("0123456789") != std::string::npos) return false;
    value = std::stoi(part);
    return true;
  };
  if (slash == std::string::npos || !number(text.substr(0, slash), shard.index) ||
      !number(text.substr(slash + 1), shard.count) || shard.count < 1 || shard.index >= shard.count)
    throw InputError("--shard", "", "expected i/n with 0 <= i < n, got \"" + text + "\"");
  return shard;
}

RunKey SweepPlan::key(std::size_t index) const { return {instances[instance_of(index)], methods[method_of(index)]}; }

// Round-robin over the runs, instance by instance, with each instance's
// methods rotated by its index: run (i, m) takes place i M + (m + i) mod M
// in the deal.  Every instance's M places are a permutation of its M
// indices, so the counts per shard are the round robin's (they differ by at
// most one), and with n = M shards method m of instance i goes to shard
// (m + i) mod n: every shard holds every method, not one each.
int SweepPlan::shard_of(std::size_t index) const {
  const std::size_t m = methods.size(), i = instance_of(index);
  const std::size_t place = i * m + (method_of(index) + i) % m;
  return static_cast<int>(place % static_cast<std::size_t>(shard.count));
}

std::vector<std::size_t> SweepPlan::slice() const {
  std::vector<std::size_t> indices;
  for (std::size_t i = 0; i < size(); ++i)
    if (shard_of(i) == shard.index) indices.push_back(i);
  return indices;
}

}  // namespace duet
