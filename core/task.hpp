// A relocation task (paper §IV-B): what allocation decides and sequencing
// orders.  In core/ so that sequencing needs nothing of allocation.
#pragma once

namespace duet {

/// A relocation task: `robot` picks `object` and places it outside the shelf.
struct Task {
  int object = 0;
  int robot = 0;
  friend bool operator==(const Task&, const Task&) = default;
};

}  // namespace duet
