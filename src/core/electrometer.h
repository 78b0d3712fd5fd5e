// The Faraday cup and electrometer (docs/rig.md): what the instrument reads of the bed's true charge.
// Resolution, range (over-range flagged and clipped), Gaussian noise, offset and drift (all zero by
// default, so that a default run reads the true charge), zeroing, the specific charge over the bed
// mass, and validity (stale input). The electrometer node is a shell around it.
#pragma once

#include <cstdint>
#include <deque>
#include <random>
#include <utility>
#include <vector>

#include "core/config.h"

namespace tribo {

struct ElectrometerReading {
  double time = 0;             // s, sim time of the reading
  double charge = 0;           // C, as the instrument shows it
  double specific_charge = 0;  // C/kg
  double bed_mass = 0;         // kg, divided by
  double range = 0;            // C, full scale
  bool overrange = false;      // |charge| beyond range: clipped to ±range
  bool valid = false;          // false while no input arrived within stale_after
};

class Electrometer {
 public:
  // bed_mass (kg): the mass it divides by until the input says otherwise; weighed = true keeps it
  // (a user who weighed the bed), false takes each input's bed mass (the simulated bed's m_b).
  Electrometer(const ElectrometerConfig& config, double bed_mass, bool weighed, std::uint64_t seed);

  // The bed's true charge (C) at sim time t, and its mass (kg). Inputs come in time order.
  void input(double t, double bead_charge, double bed_mass);

  // The periodic readings (every 1/rate s) that are due by sim time `now`, in order. The reading at
  // k/rate uses the latest input stamped at or before it, and is due once an input of its time (or a
  // later one) has come, or once `now` is past it by stale_after (then it holds the last charge and is
  // invalid): inputs arrive in no fixed order with the clock, and a reading must not take an earlier
  // instant's charge only because the newer input was still on its way.
  std::vector<ElectrometerReading> due(double now);

  // One pour into the cup at sim time t: one reading (outside the periodic ones).
  ElectrometerReading measure(double t);

  // Nulls the instrument's own error at t: the offset and the drift accumulated until then.
  void zero(double t);

  // Health: whether input is stale at `now`, and the last reading.
  bool stale(double now) const { return !have_input_ || now - last_input_ > config_.stale_after; }
  bool has_input() const { return have_input_; }
  double last_input_time() const { return last_input_; }
  const ElectrometerReading& last_reading() const { return last_reading_; }
  std::uint64_t overranges() const { return overranges_; }
  double bed_mass() const { return bed_mass_; }
  const ElectrometerConfig& config() const { return config_; }

 private:
  ElectrometerReading read(double t);

  ElectrometerConfig config_;
  double bed_mass_;
  bool weighed_;
  std::mt19937_64 rng_;
  std::deque<std::pair<double, double>> pending_;  // inputs not yet used: (stamp s, bead charge C)
  double true_charge_ = 0, last_input_ = 0;
  bool have_input_ = false;
  double zero_correction_ = 0, zero_time_ = 0;  // C, s
  std::uint64_t next_reading_ = 0, overranges_ = 0;
  ElectrometerReading last_reading_;
};

}  // namespace tribo
