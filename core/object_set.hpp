// A set of object ids (0..kMaxObjects-1), the state currency of ORP and MMTA.
#pragma once

#include <bitset>
#include <cstddef>

namespace duet {

/// Instances hold at most this many objects (validated on load and in the sampler).
inline constexpr int kMaxObjects = 128;

class ObjectSet {
 public:
  bool contains(int id) const { return bits_.test(static_cast<std::size_t>(id)); }
  void insert(int id) { bits_.set(static_cast<std::size_t>(id)); }
  void erase(int id) { bits_.reset(static_cast<std::size_t>(id)); }
  int size() const { return static_cast<int>(bits_.count()); }
  bool empty() const { return bits_.none(); }
  friend bool operator==(const ObjectSet&, const ObjectSet&) = default;

 private:
  std::bitset<kMaxObjects> bits_;
};

}  // namespace duet
