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

// The same sum in single precision, over each pair once (Newton's third law), for the production path's
// refreshes: its rounding (about 1e-6 of |E|) is far below docs/model.md's 1e-3 bound, and each pair
// costs one evaluation where the direct sum takes two. For rows i = first..last, each pair (i, j > i)
// adds q_j (x_i − x_j)/r³ to row_i (kPairLanes lanes, summed in a fixed order) and −q_i (x_i − x_j)/r³
// to column_j (accumulated): then Σ_j≠i q_j (x_i − x_j)/r³ = row_i + every part's column_i. No factor k.
// Positions and charges come in as float arrays of n beads plus kPairLanes spare entries (charge 0, at a
// bead's place or clear of every bead: they add nothing), the columns with the same spare entries
// (scratch), zero before the first part.
constexpr std::size_t kPairLanes = 16;
void pair_rows_single(const float* x, const float* y, const float* z, const float* q, std::size_t n,
                      std::size_t first, std::size_t last, double* row_x, double* row_y, double* row_z,
                      float* column_x, float* column_y, float* column_z);
// the row where the pairs split in two equal parts (two threads: rows 0..s and s..n)
std::size_t pair_split(std::size_t n);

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
