// The signal generator, amplifier and laser sensor of the shaker (docs/rig.md): it owns the drive.
// It refuses a command with a non-finite, negative or zero value, or outside the hardware envelope,
// with the reason, and the drive stays as it was; an accepted one continues the phase of the motion in
// force and starts no sooner than `command_lead` s after the controller's clock (so that the
// simulator has it before its t0) nor before the drive already scheduled. The shaker node is a shell
// around it.
#pragma once

#include <cstdint>
#include <random>
#include <string>

#include "core/config.h"
#include "core/shaker.h"

namespace tribo {

struct DriveRequest {
  double t0 = 0;             // s of sim time (earlier than now + lead: now + lead)
  double frequency = 0;      // Hz
  double amplitude = 0;      // m, target
  double ramp_duration = 0;  // s
};

struct DriveChange {
  bool accepted = false;
  std::string reason;  // why it was refused; what was done when accepted
  ShakerDrive drive;   // the drive in force (the new one when accepted)
};

class ShakerController {
 public:
  // The configuration's drive from t = 0; sensor noise seeded with `seed`.
  ShakerController(const RigConfig& config, double command_lead, std::uint64_t seed);

  // Why a request would be refused (empty: it would be accepted).
  std::string refusal(const DriveRequest& request) const;
  // At sim time `now`: a new frequency and amplitude, starting the drive again, or stopping it.
  DriveChange set_drive(const DriveRequest& request, double now);
  DriveChange start(double now);
  DriveChange stop(double now);

  // The laser sensor at sim time t: the plate's motion, its displacement with the sensor's noise.
  PlateState sense(double t);

  const ShakerMotion& motion() const { return motion_; }
  int refusals() const { return refusals_; }
  const std::string& last_refusal() const { return last_refusal_; }
  const std::string& last_event() const { return last_event_; }

 private:
  double effective_t0(double requested, double now) const;
  double start_stop_ramp(double frequency) const;
  DriveChange apply(const ShakerDrive& drive, const std::string& event, double now);

  ShakerEnvelope envelope_;
  ShakerDrive configured_;  // rig.yaml's drive: what start() resumes when nothing was driven yet
  double gravity_, lead_, sensor_noise_;
  ShakerMotion motion_;
  std::mt19937_64 rng_;
  int refusals_ = 0;
  std::string last_refusal_, last_event_ = "initial drive from rig.yaml";
};

}  // namespace tribo
