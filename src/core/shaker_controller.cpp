#include "core/shaker_controller.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tribo {

ShakerController::ShakerController(const RigConfig& c, double command_lead, std::uint64_t seed)
    : envelope_(c.envelope),
      configured_(c.drive),
      gravity_(c.gravity),
      lead_(command_lead),
      sensor_noise_(c.sensor_noise),
      rng_(seed) {
  ShakerDrive initial = c.drive;
  initial.t0 = 0;
  motion_.apply(initial);
}

std::string ShakerController::refusal(const DriveRequest& r) const {
  std::ostringstream why;
  if (!std::isfinite(r.t0) || !std::isfinite(r.frequency) || !std::isfinite(r.amplitude) ||
      !std::isfinite(r.ramp_duration))
    why << "every field must be a finite number (t0 " << r.t0 << " s, frequency " << r.frequency << " Hz, amplitude "
        << r.amplitude << " m, ramp_duration " << r.ramp_duration << " s)";
  else if (r.frequency <= 0)
    why << "frequency " << r.frequency << " Hz must be positive";
  else if (r.amplitude <= 0)
    why << "amplitude " << r.amplitude << " m must be positive (use shaker/stop to stop)";
  else if (r.ramp_duration < 0)
    why << "ramp_duration " << r.ramp_duration << " s must not be negative";
  else if (r.t0 < 0)
    why << "t0 " << r.t0 << " s must not be negative";
  else
    why << envelope_violation(envelope_, r.frequency, r.amplitude, gravity_);
  return why.str();
}

double ShakerController::effective_t0(double requested, double now) const {
  return std::max({requested, now + lead_, motion_.latest().t0});
}

DriveChange ShakerController::apply(const ShakerDrive& drive, const std::string& event, double now) {
  motion_.forget_before(now);  // drives superseded before now are never seen again: a short list
  motion_.apply(drive);
  last_event_ = event;
  return {true, event, drive};
}

DriveChange ShakerController::set_drive(const DriveRequest& r, double now) {
  const std::string why = refusal(r);
  if (!why.empty()) {
    ++refusals_;
    last_refusal_ = why;
    return {false, why, motion_.latest()};
  }
  const double t0 = effective_t0(r.t0, now);
  std::ostringstream what;
  what << "drive from t0 = " << t0 << " s: " << r.frequency << " Hz, " << r.amplitude << " m, ramp "
       << r.ramp_duration << " s";
  return apply(motion_.continued(t0, true, r.frequency, r.amplitude, r.ramp_duration), what.str(), now);
}

// A start or a stop ramps the amplitude over one period at least: a plate does not jump (a step in z_p
// of up to A would drive the plate through the beads resting on it).
double ShakerController::start_stop_ramp(double frequency) const {
  return std::max(configured_.ramp_duration, frequency > 0 ? 1.0 / frequency : 0.0);
}

DriveChange ShakerController::start(double now) {
  const ShakerDrive& in_force = motion_.latest();
  const double t0 = effective_t0(0, now);
  const double amplitude = in_force.amplitude > 0 ? in_force.amplitude : configured_.amplitude;
  const double frequency = in_force.frequency > 0 ? in_force.frequency : configured_.frequency;
  return apply(motion_.continued(t0, true, frequency, amplitude, start_stop_ramp(frequency)),
               "started at t0 = " + std::to_string(t0) + " s", now);
}

DriveChange ShakerController::stop(double now) {
  const double t0 = effective_t0(0, now);
  const ShakerDrive& in_force = motion_.latest();
  return apply(motion_.continued(t0, false, in_force.frequency, in_force.amplitude,
                                 start_stop_ramp(in_force.frequency)),
               "stopped at t0 = " + std::to_string(t0) + " s", now);
}

PlateState ShakerController::sense(double t) {
  PlateState p = motion_.at(t);
  if (sensor_noise_ > 0) p.displacement += std::normal_distribution<double>(0.0, sensor_noise_)(rng_);
  return p;
}

}  // namespace tribo
