#include "core/field.h"

#include <algorithm>
#include <numeric>
#include <cmath>

#include "core/charging.h"

namespace tribo {

namespace {

// out = base + steps × slope
void extrapolate(std::size_t n, double steps, const double* __restrict base, const double* __restrict slope,
                 double* __restrict out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = base[i] + steps * slope[i];
}

template <class T>
void resize_all(std::size_t n, std::vector<T>& a, std::vector<T>& b, std::vector<T>& c) {
  a.resize(n);
  b.resize(n);
  c.resize(n);
}

// the squared distance, m², of a bead at (x, y, z) from its line a + steps × v
inline double line_misfit2(double x, double y, double z, double ax, double ay, double az, double vx, double vy,
                           double vz, double steps) {
  const double dx = x - (ax + steps * vx), dy = y - (ay + steps * vy), dz = z - (az + steps * vz);
  return dx * dx + dy * dy + dz * dz;
}

}  // namespace

bool FieldLevel::due(const Beads& b, std::uint64_t step) const {
  const std::size_t n = b.size();
  if (!have_one || held_q.size() != n || base_x.size() != n || step >= next) return true;
  if (motion_tolerance <= 0 || step <= last) return false;
  const double steps = have_slope ? double(step - last) : 0.0;
  const double* __restrict x = b.x.data();
  const double* __restrict y = b.y.data();
  const double* __restrict z = b.z.data();
  const double* __restrict ax = at_x.data();
  const double* __restrict ay = at_y.data();
  const double* __restrict az = at_z.data();
  const double* __restrict vx = velocity_x.data();
  const double* __restrict vy = velocity_y.data();
  const double* __restrict vz = velocity_z.data();
  double misfit2[4] = {};  // four lanes: the sum vectorises, in a fixed order
  const std::size_t blocked = n - n % 4;
  for (std::size_t i0 = 0; i0 < blocked; i0 += 4)
    for (std::size_t l = 0; l < 4; ++l) {
      const std::size_t i = i0 + l;
      misfit2[l] += line_misfit2(x[i], y[i], z[i], ax[i], ay[i], az[i], vx[i], vy[i], vz[i], steps);
    }
  for (std::size_t i = blocked; i < n; ++i)
    misfit2[0] += line_misfit2(x[i], y[i], z[i], ax[i], ay[i], az[i], vx[i], vy[i], vz[i], steps);
  const double total = (misfit2[0] + misfit2[1]) + (misfit2[2] + misfit2[3]);
  return total > motion_tolerance * motion_tolerance * double(n);
}

bool FieldLevel::left_by(const Beads& b, const int* which, int count, std::uint64_t step) const {
  const std::size_t n = b.size();
  if (!have_one || at_x.size() != n || velocity_x.size() != n || motion_tolerance <= 0 || step <= last) return false;
  if (!have_slope) return true;
  const double steps = double(step - last);
  double misfit2 = 0;
  for (int c = 0; c < count; ++c) {
    const int i = which[c];
    misfit2 += line_misfit2(b.x[i], b.y[i], b.z[i], at_x[i], at_y[i], at_z[i], velocity_x[i], velocity_y[i],
                            velocity_z[i], steps);
  }
  return misfit2 > motion_tolerance * motion_tolerance * double(n);
}

void FieldLevel::begin(const Beads& b, std::uint64_t step) {
  const std::size_t n = b.size();
  const bool again = have_one && base_x.size() == n && at_x.size() == n && step > last;
  if (again) {
    const double inv = 1.0 / double(step - last);
    for (std::size_t i = 0; i < n; ++i) {
      velocity_x[i] = (b.x[i] - at_x[i]) * inv;
      velocity_y[i] = (b.y[i] - at_y[i]) * inv;
      velocity_z[i] = (b.z[i] - at_z[i]) * inv;
    }
  } else {
    velocity_x.assign(n, 0.0);
    velocity_y.assign(n, 0.0);
    velocity_z.assign(n, 0.0);
  }
  at_x.assign(b.x.begin(), b.x.end());
  at_y.assign(b.y.begin(), b.y.end());
  at_z.assign(b.z.begin(), b.z.end());
  held_q.assign(b.charge.begin(), b.charge.end());  // the refresh sees every charge as it is now
  resize_all(n, fresh_x, fresh_y, fresh_z);
}

void FieldLevel::finish(std::uint64_t step) {
  const std::size_t n = fresh_x.size();
  const bool again = have_one && base_x.size() == n && step > last;
  if (again) {
    const double inv = 1.0 / double(step - last);
    for (std::size_t i = 0; i < n; ++i) {
      slope_x[i] = (fresh_x[i] - base_x[i]) * inv;
      slope_y[i] = (fresh_y[i] - base_y[i]) * inv;
      slope_z[i] = (fresh_z[i] - base_z[i]) * inv;
    }
  } else {
    slope_x.assign(n, 0.0);
    slope_y.assign(n, 0.0);
    slope_z.assign(n, 0.0);
  }
  std::swap(base_x, fresh_x);
  std::swap(base_y, fresh_y);
  std::swap(base_z, fresh_z);
  have_slope = again;
  have_one = true;
  last = step;
  next = step + static_cast<std::uint64_t>(interval);
}

void FieldSolver::configure(const FieldSettings& settings) {
  settings_ = settings;
  settings_.refresh_interval = std::max(1, settings_.refresh_interval);
  settings_.far_interval = std::max(1, settings_.far_interval);
  settings_.threads = std::min(2, std::max(1, settings_.threads));
  near_outer_ = settings_.near_radius;
  near_inner_ = 0.5 * settings_.near_radius;
  near_field_.configure(near_inner_, near_outer_);
  // started here, once, so that no step ever starts a thread
  if (settings_.threads > 1 && !settings_.reference) helper_.start();
  reset();
}

namespace {

struct PairJob {  // the all-pairs sum over the rows first..last, into its own columns
  const float *x, *y, *z, *q;
  std::size_t n;
  double *row_x, *row_y, *row_z;
  float *column_x, *column_y, *column_z;
  std::size_t first, last;
};

void run_pairs(void* context) {
  const PairJob* j = static_cast<const PairJob*>(context);
  pair_rows_single(j->x, j->y, j->z, j->q, j->n, j->first, j->last, j->row_x, j->row_y, j->row_z, j->column_x,
                   j->column_y, j->column_z);
}

}  // namespace

void FieldSolver::load_single(const Beads& b) {
  const std::size_t n = b.size();
  // (the sums' spare entries past n: zero, so that they add nothing)
  for (auto* v : {&single_x_, &single_y_, &single_z_, &single_q_}) v->assign(n + kPairLanes, 0.0f);
  // positions relative to the first bead: single precision keeps ~1e-9 m near the bed, not near the origin
  const double ox = n ? b.x[0] : 0, oy = n ? b.y[0] : 0, oz = n ? b.z[0] : 0;
  for (std::size_t i = 0; i < n; ++i) {
    single_x_[i] = static_cast<float>(b.x[i] - ox);
    single_y_[i] = static_cast<float>(b.y[i] - oy);
    single_z_[i] = static_cast<float>(b.z[i] - oz);
    single_q_[i] = static_cast<float>(b.charge[i] * 1e10);  // C × 1e10: clear of float's denormals
  }
}

void FieldSolver::refresh_all(const Beads& b, std::uint64_t step) {
  const std::size_t n = b.size();
  // the patch at this step, if there is one (re-based beads, moved charges riding their beads): the slope
  // below takes the patch's rate, not the chord of a re-based bead's bounce
  const bool patched = have_patch_ && !split_ && patch_x_.size() == n && far_.have_one && far_.base_x.size() == n &&
                       step > far_.last;
  const double interval = patched ? double(step - far_.last) : 0.0;  // steps since the last sum
  if (patched) patch_to(n, step);
  far_.begin(b, step);
  load_single(b);
  double *fx = far_.fresh_x.data(), *fy = far_.fresh_y.data(), *fz = far_.fresh_z.data();
  if (split_) {  // the whole field first, the near part taken out below
    resize_all(n, all_x_, all_y_, all_z_);
    fx = all_x_.data();
    fy = all_y_.data();
    fz = all_z_.data();
  }
  // each pair once, in two parts of equal work (rows 0..s and s..n), each into its own columns: run on
  // one thread or two, every E_i is the same sum in the same order
  for (auto* v : {&column_a_x_, &column_a_y_, &column_a_z_, &column_b_x_, &column_b_y_, &column_b_z_})
    v->assign(n + kPairLanes, 0.0f);
  const std::size_t split = pair_split(n);
  PairJob first{single_x_.data(), single_y_.data(), single_z_.data(), single_q_.data(), n, fx, fy, fz,
                column_a_x_.data(), column_a_y_.data(), column_a_z_.data(), 0, split};
  PairJob second{single_x_.data(), single_y_.data(), single_z_.data(), single_q_.data(), n, fx, fy, fz,
                 column_b_x_.data(), column_b_y_.data(), column_b_z_.data(), split, n};
  run_in_two(helper(n), run_pairs, &first, &second);
  const double scale = kCoulombConstant * 1e-10;  // k, and the charge scaling undone
  for (std::size_t i = 0; i < n; ++i) {
    fx[i] = scale * ((fx[i] + double(column_a_x_[i])) + double(column_b_x_[i]));
    fy[i] = scale * ((fy[i] + double(column_a_y_[i])) + double(column_b_y_[i]));
    fz[i] = scale * ((fz[i] + double(column_a_z_[i])) + double(column_b_z_[i]));
  }
  ++refreshes_;
  if (split_) {
    refresh_near(b, step);  // finishes the near level
    for (std::size_t i = 0; i < n; ++i) {
      far_.fresh_x[i] = all_x_[i] - near_.base_x[i];
      far_.fresh_y[i] = all_y_[i] - near_.base_y[i];
      far_.fresh_z[i] = all_z_[i] - near_.base_z[i];
    }
  }
  far_.finish(step);
  if (patched && far_.have_slope) {
    // The chord (fresh − base)/interval is the rate of the field as the lines model it, but a re-based bead
    // left its line within the interval: the chord of its term runs from its old line to where it is now,
    // while its new line (the one the misfit check now holds it to, and the next interval's) moves at the
    // patch's rate. So the patch's terms (re-based beads, riding charges) take that rate: slope + patch
    // slope − patch/interval (the chord minus the patch's share of it, plus the patch's rate), the rest of
    // the chord unchanged.
    const double inv = 1.0 / interval;
    for (std::size_t i = 0; i < n; ++i) {
      far_.slope_x[i] += patch_slope_x_[i] - patch_x_[i] * inv;
      far_.slope_y[i] += patch_slope_y_[i] - patch_y_[i] * inv;
      far_.slope_z[i] += patch_slope_z_[i] - patch_z_[i] * inv;
    }
  }
  have_patch_ = false;  // the sum holds every bead where it is
}

namespace {

// A point charge kq (k q, V m) seen from a bead at d = x − s (m), the bead moving at w = v − u (m per step)
// relative to it: its field kq d/|d|³ (V/m) and that field's rate kq (w/|d|³ − 3 d (d·w)/|d|⁵) (V/m per
// step), both 0 where the pair does not count (r = 0; `counts` false: the source itself). Branch-free, so
// that the loops over the beads calling it vectorise.
struct MovingTerm {
  double ex, ey, ez, rate_x, rate_y, rate_z;
};
inline MovingTerm moving_term(double dx, double dy, double dz, double wx, double wy, double wz, bool counts,
                              double kq) {
  const double r2 = dx * dx + dy * dy + dz * dz;
  const bool in = counts & (r2 > 0);
  const double inv_r2 = 1.0 / (in ? r2 : 1.0);
  const double w = in ? kq * inv_r2 * std::sqrt(inv_r2) : 0.0;  // kq/|d|³
  const double along = 3 * (dx * wx + dy * wy + dz * wz) * inv_r2;
  return {w * dx, w * dy, w * dz, w * (wx - along * dx), w * (wy - along * dy), w * (wz - along * dz)};
}

// A point charge kq (k q, V m) at s moving at u (m per step), at the beads x moving at v: its field
// kq d/|d|³ (d = x − s) into e and that field's rate kq (w/|d|³ − 3 d (d·w)/|d|⁵) (w = v − u) into rate,
// each bead but `skip` (the source)
void add_moving_charge(const double* __restrict x, const double* __restrict y, const double* __restrict z,
                       const double* __restrict vx, const double* __restrict vy, const double* __restrict vz,
                       std::size_t n, std::size_t skip, double kq, double sx, double sy, double sz, double ux,
                       double uy, double uz, double* __restrict ex, double* __restrict ey, double* __restrict ez,
                       double* __restrict rate_x, double* __restrict rate_y, double* __restrict rate_z) {
  for (std::size_t i = 0; i < n; ++i) {
    const MovingTerm t = moving_term(x[i] - sx, y[i] - sy, z[i] - sz, vx[i] - ux, vy[i] - uy, vz[i] - uz, i != skip, kq);
    ex[i] += t.ex;
    ey[i] += t.ey;
    ez[i] += t.ez;
    rate_x[i] += t.rate_x;
    rate_y[i] += t.rate_y;
    rate_z[i] += t.rate_z;
  }
}

}  // namespace

void FieldSolver::patch_to(std::size_t n, std::uint64_t step) {
  if (!have_patch_ || patch_x_.size() != n) {
    for (auto* v : {&patch_x_, &patch_y_, &patch_z_, &patch_slope_x_, &patch_slope_y_, &patch_slope_z_}) v->assign(n, 0.0);
    have_patch_ = true;
  } else if (step != patch_since_) {
    const double since = double(step - patch_since_);
    for (std::size_t i = 0; i < n; ++i) {
      patch_x_[i] += since * patch_slope_x_[i];
      patch_y_[i] += since * patch_slope_y_[i];
      patch_z_[i] += since * patch_slope_z_[i];
    }
  }
  patch_since_ = step;
}

namespace {

// A change at `steps` steps into the block stepper's flights, into their moments (FieldSolver::MovedMoments):
// δ (V/m) from then on, and ρ (V/m per step) on the slope from then on, each as its share of P(n):
// δ (n − s)²/2 + ρ (n − s)³/6, s = steps, expanded in powers of n
struct MomentWeights {
  double c0_delta, c1_delta, c2_delta;            // × δ
  double c0_rate, c1_rate, c2_rate, c3_rate;      // × ρ
  explicit MomentWeights(double s)
      : c0_delta(0.5 * s * s), c1_delta(-s), c2_delta(0.5),
        c0_rate(-s * s * s / 6), c1_rate(0.5 * s * s), c2_rate(-0.5 * s), c3_rate(1.0 / 6) {}
};

inline void add_to_moments(const MomentWeights& w, double delta, double rate, double& c0, double& c1, double& c2,
                           double& c3) {
  c0 += w.c0_delta * delta + w.c0_rate * rate;
  c1 += w.c1_delta * delta + w.c1_rate * rate;
  c2 += w.c2_delta * delta + w.c2_rate * rate;
  c3 += w.c3_rate * rate;
}

// One component of the arrays a riding charge adds to: the level's base, the sum's base and slope, the
// patch's slope, and the flights' moments c0..c3 (null without them)
struct RidingAxis {
  double *level_base, *total_base, *total_slope, *patch_slope;
  double* const* moments;
};

constexpr std::size_t kRidingTile = 256;  // beads: the terms of a tile, 6 arrays of 256 doubles, fit L1

// one component of a tile's terms (field e, rate r) into the bases and slopes, the sum's base taking
// −steps × rate so that the sum's value now gains the field alone (`steps`: the steps since the sum's base)
void ride_axis(std::size_t len, const double* __restrict e, const double* __restrict r, double steps,
               double* __restrict level_base, double* __restrict total_base, double* __restrict total_slope,
               double* __restrict patch_slope) {
  for (std::size_t i = 0; i < len; ++i) {
    level_base[i] += e[i];
    total_base[i] += e[i] - steps * r[i];
    total_slope[i] += r[i];
    patch_slope[i] += r[i];
  }
}

// the same terms into the flights' moments, a change as `w` makes it
void ride_moments(std::size_t len, const double* __restrict e, const double* __restrict r, const MomentWeights& w,
                  double* __restrict c0, double* __restrict c1, double* __restrict c2, double* __restrict c3) {
  for (std::size_t i = 0; i < len; ++i) add_to_moments(w, e[i], r[i], c0[i], c1[i], c2[i], c3[i]);
}

// A point charge kq (V m) at s riding a line at u (m per step), at the beads on theirs at v: its field and
// rate into each axis's arrays (ride_axis), and into the moments if the axes have them, tile by tile
void add_riding(const double* __restrict x, const double* __restrict y, const double* __restrict z,
                const double* __restrict vx, const double* __restrict vy, const double* __restrict vz, std::size_t n,
                double kq, double sx, double sy, double sz, double ux, double uy, double uz, double steps,
                const RidingAxis (&axes)[3], const MomentWeights& w) {
  double e[3][kRidingTile], r[3][kRidingTile];
  for (std::size_t t0 = 0; t0 < n; t0 += kRidingTile) {
    const std::size_t len = std::min(kRidingTile, n - t0);
    for (std::size_t i = 0; i < len; ++i) {
      const std::size_t b = t0 + i;
      const MovingTerm t = moving_term(x[b] - sx, y[b] - sy, z[b] - sz, vx[b] - ux, vy[b] - uy, vz[b] - uz, true, kq);
      e[0][i] = t.ex;
      e[1][i] = t.ey;
      e[2][i] = t.ez;
      r[0][i] = t.rate_x;
      r[1][i] = t.rate_y;
      r[2][i] = t.rate_z;
    }
    for (int c = 0; c < 3; ++c) {
      const RidingAxis& a = axes[c];
      ride_axis(len, e[c], r[c], steps, a.level_base + t0, a.total_base + t0, a.total_slope + t0, a.patch_slope + t0);
      if (a.moments)
        ride_moments(len, e[c], r[c], w, a.moments[0] + t0, a.moments[1] + t0, a.moments[2] + t0, a.moments[3] + t0);
    }
  }
}

}  // namespace

void FieldSolver::add_riding_charge(const Beads& b, std::size_t j, double kq, std::uint64_t step,
                                    const MovedMoments* moments) {
  // the moved charge kq/k rides bead j's line: its field into the bases, its rate into the patch's slope
  // and the sum's (the sum's value now gains the field alone)
  patch_to(b.size(), step);
  const FieldLevel& L = far_;
  const RidingAxis axes[3] = {
      {far_.base_x.data(), total_base_x_.data(), total_slope_x_.data(), patch_slope_x_.data(), moments ? moments->x : nullptr},
      {far_.base_y.data(), total_base_y_.data(), total_slope_y_.data(), patch_slope_y_.data(), moments ? moments->y : nullptr},
      {far_.base_z.data(), total_base_z_.data(), total_slope_z_.data(), patch_slope_z_.data(), moments ? moments->z : nullptr}};
  add_riding(b.x.data(), b.y.data(), b.z.data(), L.velocity_x.data(), L.velocity_y.data(), L.velocity_z.data(),
             b.size(), kq, b.x[j], b.y[j], b.z[j], L.velocity_x[j], L.velocity_y[j], L.velocity_z[j],
             double(step - total_since_), axes, MomentWeights(moments ? moments->steps : 0.0));
}

bool FieldSolver::pick_rebased(const Beads& b, std::uint64_t step, bool on_clock) {
  const std::size_t n = b.size();
  const FieldLevel& L = far_;
  if (!rebasing() || step <= L.last || (on_clock && step >= L.next) || L.held_q.size() != n || L.base_x.size() != n ||
      L.motion_tolerance <= 0)
    return false;
  const double steps = double(step - L.last);
  misfit2_.resize(n);
  double total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    misfit2_[i] = line_misfit2(b.x[i], b.y[i], b.z[i], L.at_x[i], L.at_y[i], L.at_z[i], L.velocity_x[i],
                               L.velocity_y[i], L.velocity_z[i], steps);
    total += misfit2_[i];
  }
  // the largest misfits first (of equal ones the lower index), until the rest's RMS is within half the
  // tolerance: one partial sort of the rebase_beads largest
  const double allowed = 0.25 * L.motion_tolerance * L.motion_tolerance * double(n);
  rebased_.clear();
  if (total <= allowed) return false;
  const std::size_t wanted = std::min(n, static_cast<std::size_t>(settings_.rebase_beads));
  misfit_order_.resize(n);
  std::iota(misfit_order_.begin(), misfit_order_.end(), 0);
  std::partial_sort(misfit_order_.begin(), misfit_order_.begin() + wanted, misfit_order_.end(), [&](int a, int c) {
    return misfit2_[a] > misfit2_[c] || (misfit2_[a] == misfit2_[c] && a < c);
  });
  for (std::size_t k = 0; total > allowed; ++k) {
    if (k >= wanted) return false;  // more beads than rebase_beads (or than the bed) carry it
    total -= misfit2_[misfit_order_[k]];
    rebased_.push_back(misfit_order_[k]);
  }
  std::sort(rebased_.begin(), rebased_.end());
  return !rebased_.empty();
}

void FieldSolver::rebase(const Beads& b, std::uint64_t step) {
  // The level models every bead as moving on its line a + σ v (σ steps since the last sum) and E_i as
  // linear in time. A re-based bead j has left its line: in every other bead's field its term at the line
  // (charge, rate) is replaced by its term where it is, moving at its present velocity; it takes that line
  // from now on; and its own field and rate are summed anew over the others as they are.
  FieldLevel& L = far_;
  const std::size_t n = b.size();
  const double sigma = double(step - L.last);
  patch_to(n, step);
  const double* x = b.x.data();
  const double* y = b.y.data();
  const double* z = b.z.data();
  for (const int j : rebased_) {  // the columns
    const double kq = kCoulombConstant * L.held_q[j];
    const double ux = b.vx[j] * step_seconds_, uy = b.vy[j] * step_seconds_, uz = b.vz[j] * step_seconds_;
    const double lx = L.at_x[j] + sigma * L.velocity_x[j], ly = L.at_y[j] + sigma * L.velocity_y[j],
                 lz = L.at_z[j] + sigma * L.velocity_z[j];
    add_moving_charge(x, y, z, L.velocity_x.data(), L.velocity_y.data(), L.velocity_z.data(), n, j, kq, x[j], y[j],
                      z[j], ux, uy, uz, patch_x_.data(), patch_y_.data(), patch_z_.data(), patch_slope_x_.data(),
                      patch_slope_y_.data(), patch_slope_z_.data());
    add_moving_charge(x, y, z, L.velocity_x.data(), L.velocity_y.data(), L.velocity_z.data(), n, j, -kq, lx, ly,
                      lz, L.velocity_x[j], L.velocity_y[j], L.velocity_z[j], patch_x_.data(), patch_y_.data(),
                      patch_z_.data(), patch_slope_x_.data(), patch_slope_y_.data(), patch_slope_z_.data());
    L.velocity_x[j] = ux;  // the new line, through x_j now
    L.velocity_y[j] = uy;
    L.velocity_z[j] = uz;
    L.at_x[j] = x[j] - sigma * ux;
    L.at_y[j] = y[j] - sigma * uy;
    L.at_z[j] = z[j] - sigma * uz;
  }
  for (const int j : rebased_) {  // the rows: E_j and its rate from every other bead as it is
    double e[3] = {0, 0, 0}, rate[3] = {0, 0, 0};
    for (std::size_t m = 0; m < n; ++m) {
      const MovingTerm t = moving_term(x[j] - x[m], y[j] - y[m], z[j] - z[m], L.velocity_x[j] - L.velocity_x[m],
                                       L.velocity_y[j] - L.velocity_y[m], L.velocity_z[j] - L.velocity_z[m],
                                       m != static_cast<std::size_t>(j), kCoulombConstant * L.held_q[m]);
      e[0] += t.ex;
      e[1] += t.ey;
      e[2] += t.ez;
      rate[0] += t.rate_x;
      rate[1] += t.rate_y;
      rate[2] += t.rate_z;
    }
    patch_x_[j] = e[0] - (L.base_x[j] + sigma * L.slope_x[j]);
    patch_y_[j] = e[1] - (L.base_y[j] + sigma * L.slope_y[j]);
    patch_z_[j] = e[2] - (L.base_z[j] + sigma * L.slope_z[j]);
    patch_slope_x_[j] = rate[0] - L.slope_x[j];
    patch_slope_y_[j] = rate[1] - L.slope_y[j];
    patch_slope_z_[j] = rate[2] - L.slope_z[j];
  }
  ++rebases_;
  rebased_beads_ += rebased_.size();
}

void FieldSolver::refresh_near(const Beads& b, std::uint64_t step) {
  near_.begin(b, step);
  near_field_.compute(b, helper(b.size()), near_.fresh_x.data(), near_.fresh_y.data(), near_.fresh_z.data());
  near_.finish(step);
  ++near_refreshes_;
}

namespace {

inline void add_scaled(double* ex, double* ey, double* ez, std::size_t i, double w,
                       double dx, double dy, double dz) {
  ex[i] += w * dx;
  ey[i] += w * dy;
  ez[i] += w * dz;
}

// e += k dq (x − x_j)/|x − x_j|³ on every bead but j (weight 0 at r = 0: branch-free, vectorises), and
// the same to the sum t
void add_point_charge(const double* __restrict x, const double* __restrict y, const double* __restrict z,
                      std::size_t n, double xj, double yj, double zj, double kq, double* __restrict ex,
                      double* __restrict ey, double* __restrict ez, double* __restrict tx, double* __restrict ty,
                      double* __restrict tz) {
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = x[i] - xj, dy = y[i] - yj, dz = z[i] - zj;
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double safe = r2 > 0 ? r2 : 1.0;
    const double w = r2 > 0 ? kq / (safe * std::sqrt(safe)) : 0.0;
    add_scaled(ex, ey, ez, i, w, dx, dy, dz);
    add_scaled(tx, ty, tz, i, w, dx, dy, dz);
  }
}

// the same split in two: the far part f takes k dq_far (1 − share), the near part n k dq_near share,
// the sum t both
void add_point_charge_split(const double* __restrict x, const double* __restrict y, const double* __restrict z,
                            std::size_t n, double xj, double yj, double zj, double kq_far, double kq_near,
                            double inner, double inv_width, double* __restrict fx, double* __restrict fy,
                            double* __restrict fz, double* __restrict nx, double* __restrict ny,
                            double* __restrict nz, double* __restrict tx, double* __restrict ty,
                            double* __restrict tz) {
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = x[i] - xj, dy = y[i] - yj, dz = z[i] - zj;
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double safe = r2 > 0 ? r2 : 1.0;
    const double r = std::sqrt(safe);
    const double kernel = r2 > 0 ? 1.0 / (safe * r) : 0.0;
    const double share = near_share(r, inner, inv_width);
    const double wf = kq_far * (1.0 - share) * kernel, wn = kq_near * share * kernel;
    add_scaled(fx, fy, fz, i, wf, dx, dy, dz);
    add_scaled(nx, ny, nz, i, wn, dx, dy, dz);
    add_scaled(tx, ty, tz, i, wf + wn, dx, dy, dz);
  }
}

}  // namespace

void FieldSolver::add_moved_charge(const Beads& b, std::size_t j, double dq_far, double dq_near, std::uint64_t step,
                                   const MovedMoments* moments) {
  // the field of the charge moved on bead j since the refreshes, at today's positions, into the levels'
  // bases and into their sum. Without re-basing, queued and added with the others moved at this step
  // (add_queued_charges); with it, at once, because its riding rate also moves the sum's base.
  if (!rebasing()) {
    queued_.push_back({b.x[j], b.y[j], b.z[j], kCoulombConstant * dq_far, kCoulombConstant * dq_near});
    return;
  }
  add_riding_charge(b, j, kCoulombConstant * dq_far, step, moments);
  ++riding_sources_;
  changes_in_moments_ += moments != nullptr;
}

namespace {

// The queued moved charges added to the beads [first, last): tile by tile, every source over one tile
// while it is in cache (a source over all 10^4 beads streams 12 arrays through it). Each bead still takes
// the sources one after the other in the order they were queued, as bead by bead before: the same sums.
struct QueuedJob {
  const double *x, *y, *z;
  const FieldSolver::QueuedCharge* sources;
  std::size_t count, first, last;
  bool split;
  double inner, inv_width;
  double *fx, *fy, *fz, *nx, *ny, *nz, *tx, *ty, *tz;
  const FieldSolver::MovedMoments* moments;  // or null
};

constexpr std::size_t kQueuedTile = 256;  // beads: 12 arrays of 256 doubles, 24 kB, fit L1

// One component of a tile's moments: its change δ = after − before at `w`'s step, into c0..c2
void add_moments(std::size_t len, const double* __restrict before, const double* __restrict after,
                 const MomentWeights& w, double* __restrict c0, double* __restrict c1, double* __restrict c2) {
  for (std::size_t i = 0; i < len; ++i) {
    const double change = after[i] - before[i];
    c0[i] += w.c0_delta * change;
    c1[i] += w.c1_delta * change;
    c2[i] += w.c2_delta * change;
  }
}

void run_queued(void* context) {
  const QueuedJob* j = static_cast<const QueuedJob*>(context);
  const FieldSolver::MovedMoments* m = j->moments;
  double before[3][kQueuedTile];  // the tile's sum before this step's sources, for the moments
  for (std::size_t t0 = j->first; t0 < j->last; t0 += kQueuedTile) {
    const std::size_t len = std::min(kQueuedTile, j->last - t0);
    if (m) {
      std::copy(j->tx + t0, j->tx + t0 + len, before[0]);
      std::copy(j->ty + t0, j->ty + t0 + len, before[1]);
      std::copy(j->tz + t0, j->tz + t0 + len, before[2]);
    }
    for (std::size_t s = 0; s < j->count; ++s) {
      const FieldSolver::QueuedCharge& c = j->sources[s];
      if (j->split)
        add_point_charge_split(j->x + t0, j->y + t0, j->z + t0, len, c.x, c.y, c.z, c.kq_far, c.kq_near, j->inner,
                               j->inv_width, j->fx + t0, j->fy + t0, j->fz + t0, j->nx + t0, j->ny + t0, j->nz + t0,
                               j->tx + t0, j->ty + t0, j->tz + t0);
      else
        add_point_charge(j->x + t0, j->y + t0, j->z + t0, len, c.x, c.y, c.z, c.kq_far, j->fx + t0, j->fy + t0,
                         j->fz + t0, j->tx + t0, j->ty + t0, j->tz + t0);
    }
    if (m) {
      const MomentWeights w(m->steps);
      add_moments(len, before[0], j->tx + t0, w, m->x[0] + t0, m->x[1] + t0, m->x[2] + t0);
      add_moments(len, before[1], j->ty + t0, w, m->y[0] + t0, m->y[1] + t0, m->y[2] + t0);
      add_moments(len, before[2], j->tz + t0, w, m->z[0] + t0, m->z[1] + t0, m->z[2] + t0);
    }
  }
}

}  // namespace

void FieldSolver::add_queued_charges(const Beads& b, const MovedMoments* moments) {
  if (queued_.empty()) return;
  const std::size_t n = b.size();
  QueuedJob first{b.x.data(), b.y.data(), b.z.data(), queued_.data(), queued_.size(), 0, n, split_,
                  near_inner_, split_ ? 1.0 / (near_outer_ - near_inner_) : 0.0,
                  far_.base_x.data(), far_.base_y.data(), far_.base_z.data(),
                  split_ ? near_.base_x.data() : nullptr, split_ ? near_.base_y.data() : nullptr,
                  split_ ? near_.base_z.data() : nullptr,
                  total_base_x_.data(), total_base_y_.data(), total_base_z_.data(), moments};
  HelperThread* two = helper(n);
  if (two) {  // the beads in two halves, a tile boundary between them (each bead's sums are its own)
    QueuedJob second = first;
    first.last = second.first = std::min(n, (n / 2 + kQueuedTile - 1) / kQueuedTile * kQueuedTile);
    run_in_two(two, run_queued, &first, &second);
  } else {
    run_queued(&first);
  }
  moved_sources_ += queued_.size();
  if (moments) changes_in_moments_ += queued_.size();
  queued_.clear();
}

namespace {

constexpr std::size_t kMovedBlock = 8;

// whether a bead's charge moved by the threshold since either level's sum (dq_far, dq_near: its change
// since each): branch-free (| not ||), so that moved_in_block runs in lanes
inline bool moved_by(double dq_far, double dq_near, double threshold) {
  return (std::fabs(dq_far) >= threshold) | (std::fabs(dq_near) >= threshold);
}

// whether a charge of a block of kMovedBlock beads moved by the threshold. In lanes: a count, not a bool,
// and not inlined (inlined, GCC 12 takes it bead by bead again).
__attribute__((noinline)) int moved_in_block(const double* __restrict q, const double* __restrict held_far,
                                             const double* __restrict held_near, double threshold) {
  int moved = 0;
  for (std::size_t l = 0; l < kMovedBlock; ++l) moved += moved_by(q[l] - held_far[l], q[l] - held_near[l], threshold);
  return moved;
}

}  // namespace

void FieldSolver::add_moved_charges(const Beads& b, std::uint64_t step) {
  const std::size_t n = b.size();
  if (far_.held_q.size() != n || far_.base_x.size() != n || total_base_x_.size() != n) return;
  if (split_ && (near_.held_q.size() != n || near_.base_x.size() != n)) return;
  const double* __restrict q = b.charge.data();
  // Σ|q| in kLanes partial sums, added in a fixed order (one chain of n dependent adds was half of
  // this function's time at 764 beads)
  constexpr std::size_t kLanes = 8;
  double lane[kLanes] = {};
  const std::size_t blocked = n - n % kLanes;
  for (std::size_t i0 = 0; i0 < blocked; i0 += kLanes)
    for (std::size_t l = 0; l < kLanes; ++l) lane[l] += std::fabs(q[i0 + l]);
  for (std::size_t i = blocked; i < n; ++i) lane[i - blocked] += std::fabs(q[i]);
  double total = 0;
  for (double t : lane) total += t;
  const double threshold = n ? settings_.charge_tolerance * total / double(n) : 0.0;
  moved_threshold_ = threshold;
  // the beads whose charge moved by the threshold: a block of beads looked at as one (most steps, none
  // moved), each bead of a block that has one
  const double* held_far = far_.held_q.data();  // (add_if_moved writes them: no __restrict here)
  const double* held_near = split_ ? near_.held_q.data() : held_far;
  for (std::size_t j0 = 0; j0 < n; j0 += kMovedBlock) {
    const std::size_t end = std::min(n, j0 + kMovedBlock);
    if (end - j0 < kMovedBlock || moved_in_block(q + j0, held_far + j0, held_near + j0, threshold))
      for (std::size_t j = j0; j < end; ++j) add_if_moved(b, j, threshold, step);
  }
  add_queued_charges(b);
}

void FieldSolver::add_if_moved(const Beads& b, std::size_t j, double threshold, std::uint64_t step,
                               const MovedMoments* moments) {
  const double* q = b.charge.data();
  double* held_far = far_.held_q.data();
  double* held_near = split_ ? near_.held_q.data() : held_far;
  const double dq_far = q[j] - held_far[j], dq_near = q[j] - held_near[j];
  if ((dq_far != 0 || dq_near != 0) && moved_by(dq_far, dq_near, threshold)) {
    add_moved_charge(b, j, dq_far, dq_near, step, moments);
    held_far[j] = held_near[j] = q[j];
  }
}

void FieldSolver::combine(std::uint64_t step) {
  // after a refresh: the levels' sum as one linear function of the step from now on
  const std::size_t n = far_.base_x.size();
  resize_all(n, total_base_x_, total_base_y_, total_base_z_);
  resize_all(n, total_slope_x_, total_slope_y_, total_slope_z_);
  const double far_steps = double(step - far_.last);
  for (std::size_t i = 0; i < n; ++i) {
    total_base_x_[i] = far_.base_x[i] + far_steps * far_.slope_x[i];
    total_base_y_[i] = far_.base_y[i] + far_steps * far_.slope_y[i];
    total_base_z_[i] = far_.base_z[i] + far_steps * far_.slope_z[i];
    total_slope_x_[i] = far_.slope_x[i];
    total_slope_y_[i] = far_.slope_y[i];
    total_slope_z_[i] = far_.slope_z[i];
  }
  if (split_) {
    const double near_steps = double(step - near_.last);
    for (std::size_t i = 0; i < n; ++i) {
      total_base_x_[i] += near_.base_x[i] + near_steps * near_.slope_x[i];
      total_base_y_[i] += near_.base_y[i] + near_steps * near_.slope_y[i];
      total_base_z_[i] += near_.base_z[i] + near_steps * near_.slope_z[i];
      total_slope_x_[i] += near_.slope_x[i];
      total_slope_y_[i] += near_.slope_y[i];
      total_slope_z_[i] += near_.slope_z[i];
    }
  }
  if (have_patch_ && !split_) {
    const double patch_steps = double(step - patch_since_);
    for (std::size_t i = 0; i < n; ++i) {
      total_base_x_[i] += patch_x_[i] + patch_steps * patch_slope_x_[i];
      total_base_y_[i] += patch_y_[i] + patch_steps * patch_slope_y_[i];
      total_base_z_[i] += patch_z_[i] + patch_steps * patch_slope_z_[i];
      total_slope_x_[i] += patch_slope_x_[i];
      total_slope_y_[i] += patch_slope_y_[i];
      total_slope_z_[i] += patch_slope_z_[i];
    }
  }
  total_since_ = step;
}

void FieldSolver::update(const Beads& b, std::uint64_t step) {
  const std::size_t n = b.size();
  ex.resize(n);
  ey.resize(n);
  ez.resize(n);
  if (settings_.reference) {
    direct_field(b, ex.data(), ey.data(), ez.data());
    ++refreshes_;
    return;
  }
  const bool split = settings_.near_radius > 0 && n >= static_cast<std::size_t>(settings_.split_beads);
  if (split != split_) {
    split_ = split;
    reset();
  }
  far_.interval = split_ ? settings_.far_interval : settings_.refresh_interval;
  far_.motion_tolerance = split_ ? settings_.far_motion_tolerance : settings_.motion_tolerance;
  near_.interval = settings_.refresh_interval;
  near_.motion_tolerance = settings_.motion_tolerance;
  // the charge moved since the refreshes first: a refresh below must find all of it in the base, or its
  // slope would carry the last step's change on
  add_moved_charges(b, step);
  bool refreshed = true;
  if (far_.due(b, step)) {
    if (pick_rebased(b, step, true)) rebase(b, step);  // a few beads off their lines: those alone
    else refresh_all(b, step);
  }
  else if (split_ && near_.due(b, step)) refresh_near(b, step);
  else refreshed = total_base_x_.size() != n;
  if (refreshed) combine(step);
  extrapolate_all(step);
}

void FieldSolver::add_moved_charges_of(const Beads& b, const int* which, int count, std::uint64_t step,
                                       const MovedMoments* moments) {
  const std::size_t n = b.size();
  if (settings_.reference || far_.held_q.size() != n || far_.base_x.size() != n || total_base_x_.size() != n) return;
  if (split_ && (near_.held_q.size() != n || near_.base_x.size() != n)) return;
  for (int c = 0; c < count; ++c) add_if_moved(b, static_cast<std::size_t>(which[c]), moved_threshold_, step, moments);
  add_queued_charges(b, moments);
}

void FieldSolver::extrapolate_all(std::uint64_t step) {
  const std::size_t n = ex.size();
  if (settings_.reference || total_base_x_.size() != n) return;
  const double steps = double(step - total_since_);
  extrapolate(n, steps, total_base_x_.data(), total_slope_x_.data(), ex.data());
  extrapolate(n, steps, total_base_y_.data(), total_slope_y_.data(), ey.data());
  extrapolate(n, steps, total_base_z_.data(), total_slope_z_.data(), ez.data());
}

bool FieldSolver::left_extrapolation(const Beads& b, const int* which, int count, std::uint64_t step) const {
  if (settings_.reference) return false;
  return far_.left_by(b, which, count, step) || (split_ && near_.left_by(b, which, count, step));
}

bool FieldSolver::rebase_between_updates(const Beads& b, std::uint64_t step, const MovedMoments* moments) {
  if (settings_.reference || b.size() != total_base_x_.size() || !pick_rebased(b, step, false)) return false;
  const std::size_t n = b.size();
  if (moments) {  // the extrapolation now, before: its change goes into the moments
    const double steps = double(step - total_since_);
    resize_all(n, before_x_, before_y_, before_z_);
    extrapolate(n, steps, total_base_x_.data(), total_slope_x_.data(), before_x_.data());
    extrapolate(n, steps, total_base_y_.data(), total_slope_y_.data(), before_y_.data());
    extrapolate(n, steps, total_base_z_.data(), total_slope_z_.data(), before_z_.data());
    before_slope_x_.assign(total_slope_x_.begin(), total_slope_x_.end());
    before_slope_y_.assign(total_slope_y_.begin(), total_slope_y_.end());
    before_slope_z_.assign(total_slope_z_.begin(), total_slope_z_.end());
  }
  rebase(b, step);
  combine(step);  // (the sum's base now at `step`: its value now)
  if (moments) {
    const MomentWeights w(moments->steps);
    const auto add = [&](const std::vector<double>& before, const std::vector<double>& before_slope,
                         const std::vector<double>& base, const std::vector<double>& slope, double* const* m) {
      for (std::size_t i = 0; i < n; ++i)
        add_to_moments(w, base[i] - before[i], slope[i] - before_slope[i], m[0][i], m[1][i], m[2][i], m[3][i]);
    };
    add(before_x_, before_slope_x_, total_base_x_, total_slope_x_, moments->x);
    add(before_y_, before_slope_y_, total_base_y_, total_slope_y_, moments->y);
    add(before_z_, before_slope_z_, total_base_z_, total_slope_z_, moments->z);
    ++changes_in_moments_;
  }
  return true;
}

void FieldSolver::extrapolate_some(const int* which, int count, std::uint64_t step) {
  if (settings_.reference || total_base_x_.size() != ex.size()) return;
  const double steps = double(step - total_since_);
  for (int c = 0; c < count; ++c) {
    const int i = which[c];
    ex[i] = total_base_x_[i] + steps * total_slope_x_[i];
    ey[i] = total_base_y_[i] + steps * total_slope_y_[i];
    ez[i] = total_base_z_[i] + steps * total_slope_z_[i];
  }
}

double FieldSolver::applied_normal(const Beads& b, int i, const Contact& contact, const PlateCharge& plate) const {
  double cx, cy, cz;
  contact.point(b, i, cx, cy, cz);
  double ax = 0, ay = 0, az = 0;
  applied_.add(cx, cy, cz, plate, ax, ay, az);
  return ax * contact.nx + ay * contact.ny + az * contact.nz;
}

double FieldSolver::normal_at_contact(const Beads& b, int i, int j, const Contact& contact,
                                      const PlateCharge& plate) const {
  const double* q = b.charge.data();
  const double nx = contact.nx, ny = contact.ny, nz = contact.nz;
  const double to_i = contact.to_contact;  // |c − x_i|; i's own field at c is +k q_i/to_i² along n̂
  if (settings_.reference) {
    double cx, cy, cz;
    contact.point(b, i, cx, cy, cz);
    const double applied = applied_.active() ? applied_normal(b, i, contact, plate) : 0.0;
    double sx, sy, sz;
    field_at_point(b, cx, cy, cz, i, j, sx, sy, sz);
    const double others = sx * nx + sy * ny + sz * nz + applied;
    if (j < 0) return others + kCoulombConstant * q[i] / (to_i * to_i);
    const double to_j = contact.distance - to_i;  // j's field at c is −k q_j/to_j² along n̂
    return others + kCoulombConstant * (q[i] / (to_i * to_i) - q[j] / (to_j * to_j));
  }
  if (j < 0) return production_wall_normal(b, i, contact, applied_.active() ? applied_normal(b, i, contact, plate) : 0.0);
  // E at x_i holds j's −k q_j n̂/d² already: take it out, put j in at c, add i; one division for all
  // three (this runs for every loading contact at every step)
  const double dist = contact.distance, to_j = dist - to_i;
  const double inv_ij = 1.0 / (to_i * to_j * dist);
  const double inv_i = inv_ij * to_j * dist, inv_j = inv_ij * to_i * dist, inv_d = inv_ij * to_i * to_j;
  double field_normal = ex[i] * nx + ey[i] * ny + ez[i] * nz +
                        kCoulombConstant * (q[j] * (inv_d * inv_d - inv_j * inv_j) + q[i] * inv_i * inv_i);
  if (applied_.active()) field_normal += applied_normal(b, i, contact, plate);
  return field_normal;
}

}  // namespace tribo
