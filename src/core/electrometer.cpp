#include "core/electrometer.h"

#include <cmath>

namespace tribo {

Electrometer::Electrometer(const ElectrometerConfig& config, double bed_mass, bool weighed, std::uint64_t seed)
    : config_(config), bed_mass_(bed_mass), weighed_(weighed), rng_(seed) {}

void Electrometer::input(double t, double bead_charge, double bed_mass) {
  pending_.push_back({t, bead_charge});
  if (!weighed_ && bed_mass > 0) bed_mass_ = bed_mass;
}

std::vector<ElectrometerReading> Electrometer::due(double now) {
  std::vector<ElectrometerReading> readings;
  const double period = 1.0 / config_.rate;
  while (true) {
    const double t = next_reading_ * period;
    const bool arrived = !pending_.empty() && pending_.back().first >= t - 1e-12;
    if (t > now + 1e-12 && !arrived) break;
    if (!arrived && now < t + config_.stale_after) break;
    // sample and hold: the latest input at or before t
    while (pending_.size() > 1 && pending_[1].first <= t + 1e-12) pending_.pop_front();
    if (!pending_.empty() && pending_.front().first <= t + 1e-12) {
      true_charge_ = pending_.front().second;
      last_input_ = pending_.front().first;
      have_input_ = true;
    }
    readings.push_back(read(t));
    ++next_reading_;
  }
  return readings;
}

ElectrometerReading Electrometer::measure(double t) { return read(t); }

void Electrometer::zero(double t) {
  zero_correction_ = config_.offset;
  zero_time_ = t;
}

ElectrometerReading Electrometer::read(double t) {
  ElectrometerReading r;
  r.time = t;
  // zeroing cancels the offset and the drift accumulated until then, not the drift after
  double q = true_charge_ + (config_.offset - zero_correction_) + config_.drift * (t - zero_time_);
  if (config_.noise > 0) q += std::normal_distribution<double>(0.0, config_.noise)(rng_);
  if (config_.resolution > 0) q = config_.resolution * std::round(q / config_.resolution);
  r.range = config_.range;
  r.overrange = std::abs(q) > config_.range;
  if (r.overrange) q = std::copysign(config_.range, q);
  r.charge = q;
  r.bed_mass = bed_mass_;
  r.specific_charge = q / bed_mass_;
  r.valid = have_input_ && t - last_input_ <= config_.stale_after;
  overranges_ += r.overrange;
  last_reading_ = r;
  return r;
}

}  // namespace tribo
