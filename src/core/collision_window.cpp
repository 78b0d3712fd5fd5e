#include "core/collision_window.h"

#include <cmath>
#include <stdexcept>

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

std::vector<double> CollisionWindow::save() const {
  std::vector<double> values;
  for (std::size_t k = 0; k < size_; ++k) {
    const Snapshot& s = ring_[(head_ + ring_.size() - size_ + k) % ring_.size()];
    values.push_back(s.time);
    for (int t = 0; t < kContactTypes; ++t)
      values.insert(values.end(), {static_cast<double>(s.counters.count[t]), s.counters.impact_speed_sum[t],
                                   s.counters.transferred[t], s.counters.relaxed[t]});
  }
  return values;
}

void CollisionWindow::restore(const std::vector<double>& values) {
  const std::size_t per = 1 + 4 * kContactTypes;
  if (values.size() % per || values.size() / per > ring_.size())
    throw std::runtime_error("collision window: " + std::to_string(values.size()) + " values do not make at most " +
                             std::to_string(ring_.size()) + " snapshots of " + std::to_string(per));
  clear();
  head_ = 0;
  for (std::size_t p = 0; p < values.size(); p += per) {
    CollisionCounters c;
    for (int t = 0; t < kContactTypes; ++t) {
      c.count[t] = static_cast<std::uint64_t>(values[p + 1 + 4 * t]);
      c.impact_speed_sum[t] = values[p + 2 + 4 * t];
      c.transferred[t] = values[p + 3 + 4 * t];
      c.relaxed[t] = values[p + 4 + 4 * t];
    }
    sample(values[p], c);
  }
}

}  // namespace tribo
