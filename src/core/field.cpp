#include "core/field.h"

#include <cmath>
#include <thread>

#include "core/charging.h"

namespace tribo {

void direct_field(const Beads& b, double* __restrict ex, double* __restrict ey, double* __restrict ez,
                  std::size_t first, std::size_t last) {
  const std::size_t n = b.size();
  const double* __restrict x = b.x.data();
  const double* __restrict y = b.y.data();
  const double* __restrict z = b.z.data();
  const double* __restrict q = b.charge.data();
  for (std::size_t i = first; i < last; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i];
    double sx = 0, sy = 0, sz = 0;
    // all j, i included: its own term is skipped by the mask (r² = 0), keeping the loop vectorisable
    for (std::size_t j = 0; j < n; ++j) {
      const double dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double safe = r2 > 0 ? r2 : 1.0;
      const double inv = 1.0 / (safe * std::sqrt(safe));
      const double w = r2 > 0 ? q[j] * inv : 0.0;
      sx += w * dx;
      sy += w * dy;
      sz += w * dz;
    }
    ex[i] = kCoulombConstant * sx;
    ey[i] = kCoulombConstant * sy;
    ez[i] = kCoulombConstant * sz;
  }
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

void FieldSolver::configure(bool reference, int refresh_interval, int threads) {
  reference_ = reference;
  refresh_interval_ = refresh_interval < 1 ? 1 : refresh_interval;
  threads_ = threads < 1 ? 1 : threads;
  reset();
}

void FieldSolver::refresh(const Beads& b) {
  const std::size_t n = b.size();
  std::swap(prev_x_, cur_x_);
  std::swap(prev_y_, cur_y_);
  std::swap(prev_z_, cur_z_);
  cur_x_.resize(n);
  cur_y_.resize(n);
  cur_z_.resize(n);
  if (threads_ == 1 || n < 256) {
    direct_field(b, cur_x_.data(), cur_y_.data(), cur_z_.data());
  } else {
    // two halves of the targets, each summed in the same order as on one thread
    const std::size_t half = n / 2;
    std::thread worker([&] { direct_field(b, cur_x_.data(), cur_y_.data(), cur_z_.data(), half, n); });
    direct_field(b, cur_x_.data(), cur_y_.data(), cur_z_.data(), 0, half);
    worker.join();
  }
  ++refreshes_;
}

void FieldSolver::update(const Beads& b, std::uint64_t step) {
  const std::size_t n = b.size();
  ex.resize(n);
  ey.resize(n);
  ez.resize(n);
  if (reference_) {
    direct_field(b, ex.data(), ey.data(), ez.data());
    ++refreshes_;
    return;
  }
  if (step >= next_refresh_ || cur_x_.size() != n) {
    refresh(b);
    // extrapolate only from two refreshes of the same beads, one interval apart
    have_previous_ = prev_x_.size() == n && step == last_refresh_step_ + refresh_interval_;
    last_refresh_step_ = step;
    next_refresh_ = step + refresh_interval_;
  }
  // linear extrapolation from the last two refreshes (constant after a gap)
  const double a = have_previous_ ? double(step - last_refresh_step_) / refresh_interval_ : 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    ex[i] = cur_x_[i] + (have_previous_ ? a * (cur_x_[i] - prev_x_[i]) : 0.0);
    ey[i] = cur_y_[i] + (have_previous_ ? a * (cur_y_[i] - prev_y_[i]) : 0.0);
    ez[i] = cur_z_[i] + (have_previous_ ? a * (cur_z_[i] - prev_z_[i]) : 0.0);
  }
}

}  // namespace tribo
