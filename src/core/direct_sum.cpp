#include "core/direct_sum.h"

#include <cmath>

#include "core/charging.h"

namespace tribo {

namespace {

// Lanes partial sums per target, each over a fixed subset of j and added in a fixed order at the end:
// the compiler vectorises across lanes (no reordering of any one sum), so the result is the same on
// every run and on one thread or two. i's own term (r² = 0) is masked, keeping the loop branch-free.
template <class Real, std::size_t Lanes>
void lane_sum(const Real* __restrict x, const Real* __restrict y, const Real* __restrict z,
              const Real* __restrict q, std::size_t n, double* __restrict ex, double* __restrict ey,
              double* __restrict ez, std::size_t first, std::size_t last) {
  const std::size_t blocked = n - n % Lanes;
  for (std::size_t i = first; i < last; ++i) {
    const Real xi = x[i], yi = y[i], zi = z[i];
    Real sx[Lanes] = {}, sy[Lanes] = {}, sz[Lanes] = {};
    auto term = [&](std::size_t j, std::size_t l) {
      const Real dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
      const Real r2 = dx * dx + dy * dy + dz * dz;
      const Real safe = r2 > 0 ? r2 : Real(1);
      const Real w = r2 > 0 ? q[j] / (safe * std::sqrt(safe)) : Real(0);
      sx[l] += w * dx;
      sy[l] += w * dy;
      sz[l] += w * dz;
    };
    for (std::size_t j0 = 0; j0 < blocked; j0 += Lanes)
      for (std::size_t l = 0; l < Lanes; ++l) term(j0 + l, l);
    for (std::size_t j = blocked; j < n; ++j) term(j, j - blocked);
    double tx = 0, ty = 0, tz = 0;
    for (std::size_t l = 0; l < Lanes; ++l) {
      tx += sx[l];
      ty += sy[l];
      tz += sz[l];
    }
    ex[i] = kCoulombConstant * tx;
    ey[i] = kCoulombConstant * ty;
    ez[i] = kCoulombConstant * tz;
  }
}

}  // namespace

void direct_field(const Beads& b, double* ex, double* ey, double* ez, std::size_t first, std::size_t last) {
  lane_sum<double, 8>(b.x.data(), b.y.data(), b.z.data(), b.charge.data(), b.size(), ex, ey, ez, first, last);
}

namespace {

// 1/r³ of a pair that counts, 0 of one that does not (r = 0: a bead itself, or a spare entry at bead 0's
// place), branch-free
inline float inverse_cube(float r2, bool counts) {
  const float safe = counts ? r2 : 1.0f;
  return counts ? 1.0f / (safe * std::sqrt(safe)) : 0.0f;
}

// the lanes of a row, summed in a fixed order
inline void add_lanes(const float* sx, const float* sy, const float* sz, double& x, double& y, double& z) {
  double tx = 0, ty = 0, tz = 0;
  for (std::size_t l = 0; l < kPairLanes; ++l) {
    tx += sx[l];
    ty += sy[l];
    tz += sz[l];
  }
  x = tx;
  y = ty;
  z = tz;
}

}  // namespace

namespace {

// Row i, and with Two row k = i + 1 as well: each j's position and charge loaded once for both, its
// column taking row i's term, then row k's, as row by row. Blocks of j are aligned on multiples of
// kPairLanes (lane l takes the j = l mod kPairLanes), so only the first block of a row needs the mask
// j > i; the others run on r² > 0 alone, the spare entries past n adding nothing (q = 0). (The index
// mask in every block cost a third of the loop's time.) One body for both, so that a row alone (an odd
// row out) takes the very sums it takes in a pair.
template <bool Two>
__attribute__((always_inline)) inline void pair_rows_from(  // (not inlined: 3% slower at 764 beads, 10% at 95)
    const float* __restrict x, const float* __restrict y, const float* __restrict z, const float* __restrict q,
    std::size_t n, std::size_t i, double* __restrict row_x, double* __restrict row_y, double* __restrict row_z,
    float* __restrict column_x, float* __restrict column_y, float* __restrict column_z) {
  const std::size_t k = i + 1;
  const float xi = x[i], yi = y[i], zi = z[i], qi = q[i];
  const float xk = Two ? x[k] : 0.f, yk = Two ? y[k] : 0.f, zk = Two ? z[k] : 0.f, qk = Two ? q[k] : 0.f;
  float sx[kPairLanes] = {}, sy[kPairLanes] = {}, sz[kPairLanes] = {};
  float tx[kPairLanes] = {}, ty[kPairLanes] = {}, tz[kPairLanes] = {};
  auto block = [&](std::size_t j0, bool first_block) __attribute__((always_inline)) {
    for (std::size_t l = 0; l < kPairLanes; ++l) {
      const std::size_t j = j0 + l;
      const float xj = x[j], yj = y[j], zj = z[j], qj = q[j];
      const float dx = xi - xj, dy = yi - yj, dz = zi - zj;  // i's pair
      const float r2 = dx * dx + dy * dy + dz * dz;
      const float w = inverse_cube(r2, (!first_block | (j > i)) & (r2 > 0.0f));  // no &&: no branch
      const float wj = qj * w, wi = qi * w;
      sx[l] += wj * dx;
      sy[l] += wj * dy;
      sz[l] += wj * dz;
      if constexpr (Two) {
        const float ex = xk - xj, ey = yk - yj, ez = zk - zj;  // k's pair
        const float s2 = ex * ex + ey * ey + ez * ez;
        const float v = inverse_cube(s2, (!first_block | (j > k)) & (s2 > 0.0f));
        const float vj = qj * v, vk = qk * v;
        tx[l] += vj * ex;
        ty[l] += vj * ey;
        tz[l] += vj * ez;
        column_x[j] = (column_x[j] - wi * dx) - vk * ex;  // i's field at j: −q_i (x_i − x_j)/r³, then k's
        column_y[j] = (column_y[j] - wi * dy) - vk * ey;
        column_z[j] = (column_z[j] - wi * dz) - vk * ez;
      } else {
        column_x[j] -= wi * dx;
        column_y[j] -= wi * dy;
        column_z[j] -= wi * dz;
      }
    }
  };
  const std::size_t start = (i + 1) / kPairLanes * kPairLanes;
  block(start, true);
  for (std::size_t j0 = start + kPairLanes; j0 < n; j0 += kPairLanes) block(j0, false);
  add_lanes(sx, sy, sz, row_x[i], row_y[i], row_z[i]);
  if (Two) add_lanes(tx, ty, tz, row_x[k], row_y[k], row_z[k]);
}

}  // namespace

// Rows two at a time (pair_rows_from), an odd row out alone.
void pair_rows_single(const float* __restrict x, const float* __restrict y, const float* __restrict z,
                      const float* __restrict q, std::size_t n, std::size_t first, std::size_t last,
                      double* __restrict row_x, double* __restrict row_y, double* __restrict row_z,
                      float* __restrict column_x, float* __restrict column_y, float* __restrict column_z) {
  std::size_t i = first;
  for (; i + 1 < last; i += 2)
    pair_rows_from<true>(x, y, z, q, n, i, row_x, row_y, row_z, column_x, column_y, column_z);
  if (i < last) pair_rows_from<false>(x, y, z, q, n, i, row_x, row_y, row_z, column_x, column_y, column_z);
}

std::size_t pair_split(std::size_t n) {
  // rows 0..s hold as many pairs (n − 1 − i each) as rows s..n: s = n (1 − 1/√2)
  return static_cast<std::size_t>(double(n) * (1.0 - std::sqrt(0.5)));
}

void direct_field(const Beads& b, double* ex, double* ey, double* ez) { direct_field(b, ex, ey, ez, 0, b.size()); }

void field_at_point(const Beads& b, double px, double py, double pz, long skip_a, long skip_b, double& ex,
                    double& ey, double& ez) {
  double sx = 0, sy = 0, sz = 0;
  const long n = static_cast<long>(b.size());
  for (long j = 0; j < n; ++j) {
    if (j == skip_a || j == skip_b) continue;
    const double dx = px - b.x[j], dy = py - b.y[j], dz = pz - b.z[j];
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double w = b.charge[j] / (r2 * std::sqrt(r2));
    sx += w * dx;
    sy += w * dy;
    sz += w * dz;
  }
  ex = kCoulombConstant * sx;
  ey = kCoulombConstant * sy;
  ez = kCoulombConstant * sz;
}

FieldError field_error(const double* ex, const double* ey, const double* ez, const double* rx, const double* ry,
                       const double* rz, std::size_t n) {
  double relative2 = 0, difference2 = 0, reference2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = ex[i] - rx[i], dy = ey[i] - ry[i], dz = ez[i] - rz[i];
    const double d2 = dx * dx + dy * dy + dz * dz, e2 = rx[i] * rx[i] + ry[i] * ry[i] + rz[i] * rz[i];
    if (e2 > 0) relative2 += d2 / e2;
    difference2 += d2;
    reference2 += e2;
  }
  FieldError error;
  if (n > 0) error.rms_relative = std::sqrt(relative2 / double(n));
  if (reference2 > 0) error.global = std::sqrt(difference2 / reference2);
  return error;
}

}  // namespace tribo
