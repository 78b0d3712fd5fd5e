// Small rigs for the law-by-law tests: the default configuration with what a test changes.
#pragma once

#include "core/config.h"
#include "core/dem.h"

namespace tribo::testing {

inline RigConfig quiet_rig() {
  RigConfig c;           // MODEL.md defaults
  c.drive.enabled = false;
  return c;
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
