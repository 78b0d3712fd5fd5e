#include "core/shaker.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace tribo {

ShakerMotion::ShakerMotion() {
  ShakerDrive rest;
  rest.t0 = -std::numeric_limits<double>::infinity();
  rest.enabled = false;
  rest.amplitude = 0;
  segments_.push_back({rest, 0.0});
}

void ShakerMotion::apply(const ShakerDrive& drive) {
  if (drive.t0 < segments_.back().drive.t0)
    throw std::invalid_argument("shaker drive t0 goes back in time");
  const double start_amplitude = evaluate(segment_at(drive.t0), drive.t0).amplitude;
  // A drive at the same t0 replaces the one there: the newest command wins.
  while (segments_.size() > 1 && segments_.back().drive.t0 == drive.t0) segments_.pop_back();
  segments_.push_back({drive, start_amplitude});
}

std::vector<ShakerDrive> ShakerMotion::drives() const {
  std::vector<ShakerDrive> d;
  for (const Segment& s : segments_)
    if (s.drive.t0 > -std::numeric_limits<double>::infinity()) d.push_back(s.drive);
  return d;
}

void ShakerMotion::forget_before(double t) {
  std::size_t in_force = 0;  // the last segment with t0 <= t
  while (in_force + 1 < segments_.size() && segments_[in_force + 1].drive.t0 <= t) ++in_force;
  if (in_force > 0) segments_.erase(segments_.begin(), segments_.begin() + static_cast<std::ptrdiff_t>(in_force));
}

std::vector<ShakerMotion::Applied> ShakerMotion::applied() const {
  std::vector<Applied> a;
  for (const Segment& s : segments_)
    if (s.drive.t0 > -std::numeric_limits<double>::infinity()) a.push_back({s.drive, s.start_amplitude});
  return a;
}

ShakerMotion ShakerMotion::restore(const std::vector<Applied>& drives) {
  ShakerMotion m;
  for (const Applied& a : drives) {
    if (!(a.drive.t0 >= m.segments_.back().drive.t0))
      throw std::invalid_argument("shaker drive t0 goes back in time");
    if (a.drive.t0 == m.segments_.back().drive.t0 && m.segments_.size() > 1) m.segments_.pop_back();
    m.segments_.push_back({a.drive, a.start_amplitude});
  }
  return m;  // (the rest before a first drive kept after forgetting is never asked for again)
}

ShakerDrive ShakerMotion::continued(double t0, bool enabled, double frequency, double amplitude,
                                    double ramp_duration) const {
  const PlateState now = at(t0);
  ShakerDrive d;
  d.t0 = t0;
  d.enabled = enabled;
  d.frequency = frequency;
  d.amplitude = amplitude;
  d.phase = std::isfinite(t0) ? std::fmod(now.phase, 2 * M_PI) : 0.0;
  d.ramp_duration = ramp_duration;
  return d;
}

const ShakerMotion::Segment& ShakerMotion::segment_at(double t) const {
  // Few segments and the last one is nearly always the answer: search from the back.
  for (auto it = segments_.rbegin(); it != segments_.rend(); ++it)
    if (it->drive.t0 <= t) return *it;
  return segments_.front();
}

const ShakerDrive& ShakerMotion::drive_at(double t) const { return segment_at(t).drive; }

PlateState ShakerMotion::at(double t) const { return evaluate(segment_at(t), t); }

PlateState ShakerMotion::evaluate(const Segment& s, double t) {
  const ShakerDrive& d = s.drive;
  PlateState p;
  p.frequency = d.frequency;
  const double target = d.enabled ? d.amplitude : 0.0;
  const double elapsed = std::isfinite(d.t0) ? t - d.t0 : 0.0;
  double amplitude = target, amplitude_rate = 0;  // m, m/s
  if (d.ramp_duration > 0 && elapsed < d.ramp_duration) {
    amplitude_rate = (target - s.start_amplitude) / d.ramp_duration;
    amplitude = s.start_amplitude + amplitude_rate * elapsed;
  }
  const double omega = 2 * M_PI * d.frequency;
  const double phase = d.phase + omega * elapsed;
  const double sn = std::sin(phase), cs = std::cos(phase);
  p.amplitude = amplitude;
  p.phase = phase;
  p.displacement = amplitude * sn;
  p.velocity = amplitude * omega * cs + amplitude_rate * sn;
  p.acceleration = -amplitude * omega * omega * sn + 2 * amplitude_rate * omega * cs;
  return p;
}

}  // namespace tribo
