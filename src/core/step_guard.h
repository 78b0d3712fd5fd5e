// Guards on the state after each step (issue "Long runs survive faults"): a non-finite position, velocity
// or charge, a bead outside the box, or an overlap deeper than a bound stops a run with one diagnostic
// instead of carrying garbage to the end. The checks read the beads once per step, a few percent of the
// step's own reads (docs/performance.md measures it).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "core/dem.h"

namespace tribo {

struct StepLimits {
  double max_overlap_fraction = 0.05;  // δ over the smaller diameter (a wall: over the bead's)
  double escape_margin = 0;            // m beyond the box a centre may reach; 0: one bead diameter
  double ceiling = 1.0;                // m above the plate's mean position (no lid: the wall is unbounded)
};

struct StepFault {
  std::string what;  // "non-finite state", "left the box", "overlap too deep"
  int bead = -1;
  double x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0, charge = 0;  // m, m/s, C
  std::uint64_t step = 0;
  double time = 0;       // s
  std::string detail;    // the bound that was crossed, the other body of a contact
  std::string contacts;  // the bead's contacts at the last step
  std::string message() const;  // one paragraph, for a log or stderr
};

// The first fault of the current state, if any.
std::optional<StepFault> check_state(const DemSystem& system, const StepLimits& limits);

// Steps a system with the guards after every step. A copy of the system taken every `copy_every` steps
// that passed lets the state just before a fault be replayed exactly (the step is deterministic), without
// a copy per step.
class GuardedStepper {
 public:
  GuardedStepper(DemSystem& system, const StepLimits& limits, std::uint64_t copy_every = 1000)
      : system_(system), limits_(limits), copy_every_(copy_every), last_good_(system),
        last_good_step_(system.step_count()) {}
  // One step, then the guards; the first fault, if any (the system is then in the faulty state).
  std::optional<StepFault> step();
  // The state one step before the fault, replayed from the last good copy into a checkpoint file at `path`.
  void write_state_before_fault(const std::string& path);

 private:
  DemSystem& system_;
  StepLimits limits_;
  std::uint64_t copy_every_;
  DemSystem last_good_;
  std::uint64_t last_good_step_;
  std::uint64_t fault_step_ = 0;
};

}  // namespace tribo
