#include "core/near_field.h"

#include <cmath>

#include "core/charging.h"

namespace tribo {

namespace {

struct NearJob {  // the near part for the sorted targets first..last
  const float *x, *y, *z, *q;  // sorted by cell, relative to the grid's corner, q × 1e10
  const int *cell_start, *cell_of, *sorted;
  int nx, ny, nz;
  float inner, outer, inv_width;
  double *ex, *ey, *ez;
  std::size_t first, last;
};

constexpr std::size_t kNearLanes = 16;

// adds the near part of sources begin..end to a target's lane sums (lane = offset in the range mod
// lanes). The last block runs whole, its lanes past `end` masked: the sorted arrays carry kNearLanes
// spare entries, and a scalar remainder would cost more than the block.
void near_row(const float* __restrict x, const float* __restrict y, const float* __restrict z,
              const float* __restrict q, std::size_t begin, std::size_t end, float xi, float yi, float zi,
              float outer2, float inner, float inv_width, float* __restrict sx, float* __restrict sy,
              float* __restrict sz) {
  const std::size_t count = end - begin;
  x += begin;
  y += begin;
  z += begin;
  q += begin;
  for (std::size_t j0 = 0; j0 < count; j0 += kNearLanes)
    for (std::size_t l = 0; l < kNearLanes; ++l) {
      const std::size_t j = j0 + l;
      const float dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
      const float r2 = dx * dx + dy * dy + dz * dz;
      const bool in = (r2 > 0.0f) & (r2 < outer2) & (j < count);  // no &&: a branch would stop the vectoriser
      const float safe = in ? r2 : 1.0f;
      const float r = std::sqrt(safe);
      const float w = in ? q[j] * near_share(r, inner, inv_width) / (safe * r) : 0.0f;
      sx[l] += w * dx;
      sy[l] += w * dy;
      sz[l] += w * dz;
    }
}

// Lane sums per target over the 3×3 rows of 3 cells around it (each row contiguous in the sorted
// order), in a fixed order, as in lane_sum
void run_near(void* context) {
  const NearJob& J = *static_cast<const NearJob*>(context);
  const float outer2 = J.outer * J.outer;
  for (std::size_t k = J.first; k < J.last; ++k) {
    const int cell = J.cell_of[k];
    const int cx = cell % J.nx, cy = (cell / J.nx) % J.ny, cz = cell / (J.nx * J.ny);
    float sx[kNearLanes] = {}, sy[kNearLanes] = {}, sz[kNearLanes] = {};
    const int x0 = std::max(cx - 1, 0), x1 = std::min(cx + 1, J.nx - 1);
    for (int gz = std::max(cz - 1, 0); gz <= std::min(cz + 1, J.nz - 1); ++gz)
      for (int gy = std::max(cy - 1, 0); gy <= std::min(cy + 1, J.ny - 1); ++gy) {
        const int row = J.nx * (gy + J.ny * gz);
        near_row(J.x, J.y, J.z, J.q, J.cell_start[row + x0], J.cell_start[row + x1 + 1], J.x[k], J.y[k], J.z[k],
                 outer2, J.inner, J.inv_width, sx, sy, sz);
      }
    double tx = 0, ty = 0, tz = 0;
    for (std::size_t l = 0; l < kNearLanes; ++l) {
      tx += sx[l];
      ty += sy[l];
      tz += sz[l];
    }
    const int i = J.sorted[k];
    J.ex[i] = kCoulombConstant * 1e-10 * tx;  // undo the charge scaling
    J.ey[i] = kCoulombConstant * 1e-10 * ty;
    J.ez[i] = kCoulombConstant * 1e-10 * tz;
  }
}

}  // namespace

void NearField::compute(const Beads& b, HelperThread* helper, double* ex, double* ey, double* ez) {
  const std::size_t n = b.size();
  // a cell grid over the beads' bounding box, cells at least `outer` wide (wider when a bead far from
  // the rest would make the grid much larger than the bed)
  double lo[3] = {b.x[0], b.y[0], b.z[0]}, hi[3] = {b.x[0], b.y[0], b.z[0]};
  for (std::size_t i = 0; i < n; ++i) {
    lo[0] = std::min(lo[0], b.x[i]); hi[0] = std::max(hi[0], b.x[i]);
    lo[1] = std::min(lo[1], b.y[i]); hi[1] = std::max(hi[1], b.y[i]);
    lo[2] = std::min(lo[2], b.z[i]); hi[2] = std::max(hi[2], b.z[i]);
  }
  const double most_cells = std::max(4.0 * double(n), 4096.0);
  double h = outer_;
  int dims[3];
  for (int grow = 0;; ++grow) {
    double cells = 1;
    for (int d = 0; d < 3; ++d) {
      dims[d] = static_cast<int>((hi[d] - lo[d]) / h) + 1;
      cells *= dims[d];
    }
    if (cells <= most_cells) break;
    h *= 1.5;
  }
  // room for the largest grid allowed above, taken once: later refreshes allocate nothing
  if (grid_.cell_capacity() < static_cast<std::size_t>(most_cells) + 2) grid_.reserve(static_cast<std::size_t>(most_cells) + 1, n);
  grid_.bin(b.x.data(), b.y.data(), b.z.data(), n, lo, h, dims);
  // spare entries for near_row's last block: finite, as masked lanes still multiply them by 0
  for (auto* v : {&sorted_x_, &sorted_y_, &sorted_z_, &sorted_q_}) v->assign(n + kNearLanes, 0.0f);
  sorted_cell_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const int i = grid_.bead_at(k);
    sorted_x_[k] = static_cast<float>(b.x[i] - lo[0]);
    sorted_y_[k] = static_cast<float>(b.y[i] - lo[1]);
    sorted_z_[k] = static_cast<float>(b.z[i] - lo[2]);
    sorted_q_[k] = static_cast<float>(b.charge[i] * 1e10);  // C × 1e10: clear of float's denormals
    sorted_cell_[k] = grid_.cell_of(i);
  }
  NearJob first{sorted_x_.data(), sorted_y_.data(), sorted_z_.data(), sorted_q_.data(), grid_.start_data(),
                sorted_cell_.data(), grid_.sorted_data(), dims[0], dims[1], dims[2], float(inner_),
                float(outer_), float(1.0 / (outer_ - inner_)), ex, ey, ez, 0, n};
  NearJob second = first;
  second.first = first.last = n / 2;
  run_in_two(helper, run_near, &first, &second);
}

}  // namespace tribo
