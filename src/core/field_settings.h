// How the production field is computed (docs/model.md §4): the knobs of FieldSolver, read from charging.yaml.
#pragma once

namespace tribo {

struct FieldSettings {
  bool reference = false;  // true: the direct all-pairs sum every step (the reference path)
  int threads = 2;         // threads of the direct sums (1 or 2)
  // Beds of fewer beads sum on one thread whatever `threads` says: handing half a sum to the second thread
  // and waiting for it cost more than the half (2026-12-18, this 2-core virtual machine: the 8 g bed's
  // 764 beads 0.75 (block) and 0.84 (fixed) of the time on one thread, 1500 beads the same or better on one;
  // docs/performance.md).
  int thread_beads = 2000;  // beads
  // the near part (the whole field in a bed too small to split): refreshed every `refresh_interval`
  // steps, and early once the beads' RMS misfit against its linear extrapolation exceeds
  // `motion_tolerance`
  int refresh_interval = 30;       // steps
  double motion_tolerance = 2e-7;  // m; 0: never early
  // a bead's charge change since the field last held it is added exactly once it exceeds this fraction
  // of the bed's mean |q| (0: every change at once)
  double charge_tolerance = 1e-4;
  // An early refresh of a whole (unsplit) field whose misfit a few beads carry (an impact throws one or
  // two off their lines): at most `rebase_beads` beads are put on new lines through their present
  // positions and velocities and their rows and columns of the field made anew, O(N) each, where the
  // all-pairs sum costs O(N²); the sum still comes every refresh_interval steps. 0: always the sum.
  int rebase_beads = 0;
  // Beds of at least `split_beads` beads split the field smoothly at `near_radius`: pairs closer than
  // near_radius/2 are near, pairs beyond near_radius far, a smoothstep in between. The far part, which
  // changes slowly, is refreshed (an all-pairs sum) every `far_interval` steps or once the misfit exceeds
  // `far_motion_tolerance`; the near part, from a cell grid, as above.
  int split_beads = 2000;
  double near_radius = 6e-3;           // m
  int far_interval = 600;              // steps
  double far_motion_tolerance = 1e-6;  // m
};

}  // namespace tribo
