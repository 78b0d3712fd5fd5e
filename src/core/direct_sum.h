// The direct sums of the bead charges' field (docs/model.md §4): point charges, all pairs, no cut-off.
// The reference path uses them every step; the production path (field.h) for its refreshes.
#pragma once

#include <cstddef>

#include "core/beads.h"

namespace tribo {

// Reference: E_i = k Σ_{j≠i} q_j (x_i − x_j)/|x_i − x_j|³ for every bead, by direct summation.
// `first`..`last` selects the beads i to compute (for splitting the work); sources are all beads.
void direct_field(const Beads& beads, double* ex, double* ey, double* ez, std::size_t first, std::size_t last);
void direct_field(const Beads& beads, double* ex, double* ey, double* ez);

// The same sum in single precision (16 lanes), for the production path's refreshes: its rounding
// (about 1e-6 of |E|) is far below docs/model.md's 1e-3 bound, and it runs twice as fast. Positions and
// charges come in as float arrays of n beads; E goes out in double.
void direct_field_single(const float* x, const float* y, const float* z, const float* q, std::size_t n, double* ex,
                         double* ey, double* ez, std::size_t first, std::size_t last);

// E at a point from all beads except `skip_a` and `skip_b` (−1: none).
void field_at_point(const Beads& beads, double x, double y, double z, long skip_a, long skip_b, double& ex,
                    double& ey, double& ez);

// How far a field (ex, ey, ez) is from the direct sum (reference_*) over n beads: docs/model.md §4's
// RMS relative error sqrt(mean_i |E_i − E_i^ref|²/|E_i^ref|²) (beads with E^ref = 0 count as exact), and
// the global sqrt(Σ|E − E^ref|²/Σ|E^ref|²). The bound the production field meets is on the first.
struct FieldError {
  double rms_relative = 0;
  double global = 0;
};
FieldError field_error(const double* ex, const double* ey, const double* ez, const double* reference_x,
                       const double* reference_y, const double* reference_z, std::size_t n);

}  // namespace tribo
