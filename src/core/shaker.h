// Shaker kinematics (docs/model.md §3): z_p(t) = A(t) sin(θ(t)), θ(t) = θ0 + 2πν (t − t0), with drives that
// take effect at their t0, phase-continuously, and an optional linear amplitude ramp.
#pragma once

#include <vector>

namespace tribo {

// "From sim time t0 on: enabled, ν, A, phase at t0, amplitude ramp" (docs/rig.md, shaker/drive).
struct ShakerDrive {
  double t0 = 0;             // s, sim time the drive takes effect
  bool enabled = true;
  double frequency = 20;     // Hz
  double amplitude = 1.5e-3; // m, target amplitude (reached after ramp_duration)
  double phase = 0;          // rad, phase θ at t0
  double ramp_duration = 0;  // s, linear ramp from the amplitude in force at t0 to `amplitude`
};

// Γ = A ω²/g, the peak plate acceleration in units of g (0 without gravity).
inline double relative_acceleration(double amplitude, double frequency, double gravity) {
  const double omega = 2 * 3.14159265358979323846 * frequency;
  return gravity > 0 ? amplitude * omega * omega / gravity : 0.0;
}

struct PlateState {
  double displacement = 0;   // m, z_p
  double velocity = 0;       // m/s
  double acceleration = 0;   // m/s^2
  double frequency = 0;      // Hz
  double amplitude = 0;      // m, instantaneous A(t)
  double phase = 0;          // rad, θ(t)
};

class ShakerMotion {
 public:
  ShakerMotion();  // at rest (disabled) from t = −∞

  // Applies `drive` from drive.t0 on; drives must come in non-decreasing t0. The amplitude at t0
  // of the motion in force becomes the ramp's start, so the displacement stays continuous when the
  // ramp is non-zero and the phase is continued (see continued()).
  void apply(const ShakerDrive& drive);

  // A drive that starts at t0 with the phase the current motion has there: the phase-continuous way
  // to change frequency or amplitude.
  ShakerDrive continued(double t0, bool enabled, double frequency, double amplitude,
                        double ramp_duration) const;

  PlateState at(double t) const;
  const ShakerDrive& drive_at(double t) const;
  const ShakerDrive& latest() const { return segments_.back().drive; }
  // The drives applied, in order (the rest state before the first is implied, unless forgotten).
  std::vector<ShakerDrive> drives() const;

  // Forgets the drives that no time from t on can see (each superseded by a later one with t0 <= t): the
  // motion at t and after is unchanged, and a run whose drive changes often keeps a short list.
  void forget_before(double t);
  // Each drive held with the amplitude in force at its t0 (where its ramp starts), for checkpoints;
  // restore() makes the same motion from them, bit for bit, forgotten drives or not.
  struct Applied {
    ShakerDrive drive;
    double start_amplitude;  // m
  };
  std::vector<Applied> applied() const;
  static ShakerMotion restore(const std::vector<Applied>& drives);

 private:
  struct Segment {
    ShakerDrive drive;
    double start_amplitude;  // m, amplitude in force at drive.t0
  };
  const Segment& segment_at(double t) const;
  static PlateState evaluate(const Segment& s, double t);
  std::vector<Segment> segments_;
};

}  // namespace tribo
