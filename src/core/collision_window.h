// Collision bookkeeping over a moving window (docs/model.md §6): per contact type, the collisions that began
// in the last `window` seconds, their mean normal impact speed and the mean charge moved per collision.
#pragma once

#include <cstddef>
#include <vector>

#include "core/dem.h"

namespace tribo {

struct ContactTypeWindow {
  std::uint64_t count = 0;          // collisions that began in the window
  double rate = 0;                  // 1/s
  double mean_impact_speed = 0;     // m/s
  double mean_transferred = 0;      // C per collision, ΔQ^t (onto the bead; bead–bead: |Δq|)
  double mean_relaxed = 0;          // C per collision, ΔQ^r
};

struct WindowStats {
  double window = 0;  // s actually covered (shorter than asked at the start of a run)
  ContactTypeWindow type[kContactTypes];
};

// Keeps snapshots of the cumulative counters, one per `sample` call, enough to span the window; the
// window's figures are differences of two snapshots. Sized once: sampling allocates nothing.
class CollisionWindow {
 public:
  // `window` s long, sampled every `interval` s of sim time
  CollisionWindow(double window, double interval);
  void clear() { size_ = 0; }
  void sample(double time, const CollisionCounters& counters);
  WindowStats stats() const;  // over the snapshots held (the last one ends the window)
  double window() const { return window_; }
  // The snapshots held, oldest first, as flat numbers (time, then per contact type count, impact speed
  // sum, transferred, relaxed), and back: what a checkpoint of a run keeps of the window.
  std::vector<double> save() const;
  void restore(const std::vector<double>& values);  // throws std::runtime_error on a malformed list

 private:
  struct Snapshot {
    double time;
    CollisionCounters counters;
  };
  double window_;
  std::vector<Snapshot> ring_;
  std::size_t head_ = 0, size_ = 0;  // head_: where the next snapshot goes
};

}  // namespace tribo
