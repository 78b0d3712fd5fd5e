// The near part of the bead charges' field in a large bed (docs/model.md §4, the production path's split):
// each pair's field weighted by a smoothstep share, 1 closer than `inner`, 0 beyond `outer`, summed over the
// cells around each bead in single precision. The far part, 1 − share, is FieldSolver's.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "core/beads.h"
#include "core/cell_grid.h"
#include "core/helper_thread.h"

namespace tribo {

// The near part's share of a pair at distance r: 1 inside `inner`, 0 beyond `inner + 1/inv_width`, a
// smoothstep between (continuous with its slope, so that the far part changes smoothly as beads move).
template <class Real>
inline Real near_share(Real r, Real inner, Real inv_width) {
  const Real t = std::min(std::max((r - inner) * inv_width, Real(0)), Real(1));  // branch-free: vectorises
  return Real(1) - t * t * (Real(3) - Real(2) * t);
}

class NearField {
 public:
  void configure(double inner, double outer) {
    inner_ = inner;
    outer_ = outer;
  }
  // The near part at every bead, V/m, into ex, ey, ez; the targets split in two halves run by run_in_two.
  // Each E_i is summed in one fixed order, so one thread or two give the same field.
  void compute(const Beads& beads, HelperThread* helper, double* ex, double* ey, double* ez);

 private:
  double inner_ = 0, outer_ = 0;  // m
  CellGrid grid_;
  std::vector<int> sorted_cell_;                                  // the cell of each sorted bead
  std::vector<float> sorted_x_, sorted_y_, sorted_z_, sorted_q_;  // m from the grid's corner; C × 1e10
};

}  // namespace tribo
