#include "core/collision_window.h"

#include <cmath>

namespace tribo {

CollisionWindow::CollisionWindow(double window, double interval) : window_(window) {
  const std::size_t spans = interval > 0 ? static_cast<std::size_t>(std::ceil(window / interval - 1e-9)) : 1;
  ring_.resize(spans + 1);  // the window's start and end snapshots, and those between
}

void CollisionWindow::sample(double time, const CollisionCounters& counters) {
  ring_[head_] = {time, counters};
  head_ = (head_ + 1) % ring_.size();
  if (size_ < ring_.size()) ++size_;
}

WindowStats CollisionWindow::stats() const {
  WindowStats w;
  if (size_ < 2) return w;
  const Snapshot& last = ring_[(head_ + ring_.size() - 1) % ring_.size()];
  const Snapshot& first = ring_[(head_ + ring_.size() - size_) % ring_.size()];
  w.window = last.time - first.time;
  for (int t = 0; t < kContactTypes; ++t) {
    ContactTypeWindow& c = w.type[t];
    c.count = last.counters.count[t] - first.counters.count[t];
    if (w.window > 0) c.rate = c.count / w.window;
    if (c.count == 0) continue;
    c.mean_impact_speed = (last.counters.impact_speed_sum[t] - first.counters.impact_speed_sum[t]) / c.count;
    c.mean_transferred = (last.counters.transferred[t] - first.counters.transferred[t]) / c.count;
    c.mean_relaxed = (last.counters.relaxed[t] - first.counters.relaxed[t]) / c.count;
  }
  return w;
}

}  // namespace tribo
