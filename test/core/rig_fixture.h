// Small rigs for the law-by-law tests: the default configuration with what a test changes.
#pragma once

#include <initializer_list>
#include <sstream>

#include "core/bed.h"
#include "core/config.h"
#include "core/dem.h"

namespace tribo::testing {

inline RigConfig quiet_rig() {
  RigConfig c;           // docs/model.md defaults
  c.drive.enabled = false;
  return c;
}

// The default rig with a bed of `mass` kg that settles for at most `settle_time_max` s.
inline RigConfig bed_rig(double mass, double settle_time_max = 0.3, bool charging = false) {
  RigConfig c;
  c.bed_mass = mass;
  c.settle_time_max = settle_time_max;
  c.charging.enabled = charging;
  return c;
}

// A settled, charging 8 g bed (764 beads); its field is split into near and far parts when
// split_beads ≤ 764, as in large beds.
inline DemSystem settled_charging_bed_8g(int split_beads, RigConfig::Stepper stepper = RigConfig::Stepper::fixed) {
  RigConfig c = bed_rig(8e-3, 0.3, true);
  c.charging.field.split_beads = split_beads;
  c.stepper = stepper;
  DemSystem s(c);
  build_settled_bed(s, c);
  return s;
}

// Each of `into` takes the state of `from` through one checkpoint: systems of other settings (stepper,
// threads) continue one bed.
inline void restore_each(const DemSystem& from, std::initializer_list<DemSystem*> into) {
  std::stringstream checkpoint;
  from.save(checkpoint);
  for (DemSystem* s : into) {
    checkpoint.clear();
    checkpoint.seekg(0);
    s->restore(checkpoint);
  }
}

// Steps until `done()` or `max_time` s of sim time; returns whether done() became true.
template <class Done>
bool run_until(DemSystem& s, double max_time, Done done) {
  const double end = s.time() + max_time;
  while (s.time() < end) {
    s.step();
    if (done()) return true;
  }
  return false;
}

}  // namespace tribo::testing
