#include "core/field.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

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

void direct_field_single(const float* x, const float* y, const float* z, const float* q, std::size_t n, double* ex,
                         double* ey, double* ez, std::size_t first, std::size_t last) {
  lane_sum<float, 16>(x, y, z, q, n, ex, ey, ez, first, last);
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

struct HelperThread::State {
  std::mutex mutex;
  std::condition_variable wake, done;
  Job job = nullptr;
  void* context = nullptr;
  bool pending = false, quit = false;
  std::thread thread;
};

HelperThread::HelperThread() : state_(new State) {
  State* s = state_;
  s->thread = std::thread([s] {
    std::unique_lock<std::mutex> lock(s->mutex);
    while (true) {
      s->wake.wait(lock, [s] { return s->pending || s->quit; });
      if (s->quit) return;
      lock.unlock();
      s->job(s->context);
      lock.lock();
      s->pending = false;
      s->done.notify_one();
    }
  });
}

HelperThread::~HelperThread() {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->quit = true;
  }
  state_->wake.notify_one();
  state_->thread.join();
  delete state_;
}

void HelperThread::start(Job job, void* context) {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->job = job;
    state_->context = context;
    state_->pending = true;
  }
  state_->wake.notify_one();
}

void HelperThread::wait() {
  std::unique_lock<std::mutex> lock(state_->mutex);
  state_->done.wait(lock, [this] { return !state_->pending; });
}

namespace {

// the near part's share of a pair at distance r: 1 inside `inner`, 0 beyond `outer`, a smoothstep between
// (continuous with its slope, so that the far part, 1 − share, changes smoothly as beads move)
template <class Real>
inline Real near_share(Real r, Real inner, Real inv_width) {
  const Real t = std::min(std::max((r - inner) * inv_width, Real(0)), Real(1));  // branch-free: vectorises
  return Real(1) - t * t * (Real(3) - Real(2) * t);
}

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
  const double* __restrict vx = pace_x.data();
  const double* __restrict vy = pace_y.data();
  const double* __restrict vz = pace_z.data();
  double misfit2[4] = {};  // four lanes: the sum vectorises, in a fixed order
  const std::size_t blocked = n - n % 4;
  for (std::size_t i0 = 0; i0 < blocked; i0 += 4)
    for (std::size_t l = 0; l < 4; ++l) {
      const std::size_t i = i0 + l;
      const double dx = x[i] - (ax[i] + steps * vx[i]);
      const double dy = y[i] - (ay[i] + steps * vy[i]);
      const double dz = z[i] - (az[i] + steps * vz[i]);
      misfit2[l] += dx * dx + dy * dy + dz * dz;
    }
  for (std::size_t i = blocked; i < n; ++i) {
    const double dx = x[i] - (ax[i] + steps * vx[i]);
    const double dy = y[i] - (ay[i] + steps * vy[i]);
    const double dz = z[i] - (az[i] + steps * vz[i]);
    misfit2[0] += dx * dx + dy * dy + dz * dz;
  }
  const double total = (misfit2[0] + misfit2[1]) + (misfit2[2] + misfit2[3]);
  return total > motion_tolerance * motion_tolerance * double(n);
}

void FieldLevel::begin(const Beads& b, std::uint64_t step) {
  const std::size_t n = b.size();
  const bool again = have_one && base_x.size() == n && at_x.size() == n && step > last;
  if (again) {
    const double inv = 1.0 / double(step - last);
    for (std::size_t i = 0; i < n; ++i) {
      pace_x[i] = (b.x[i] - at_x[i]) * inv;
      pace_y[i] = (b.y[i] - at_y[i]) * inv;
      pace_z[i] = (b.z[i] - at_z[i]) * inv;
    }
  } else {
    pace_x.assign(n, 0.0);
    pace_y.assign(n, 0.0);
    pace_z.assign(n, 0.0);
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
  // started here, once, so that no step ever starts a thread
  if (settings_.threads > 1 && !settings_.reference) helper_.start();
  reset();
}

namespace {

struct HalfJob {  // the all-pairs sum for targets first..last
  const float *x, *y, *z, *q;
  std::size_t n;
  double *ex, *ey, *ez;
  std::size_t first, last;
};

void run_half(void* context) {
  const HalfJob* j = static_cast<const HalfJob*>(context);
  direct_field_single(j->x, j->y, j->z, j->q, j->n, j->ex, j->ey, j->ez, j->first, j->last);
}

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

void FieldSolver::run_split(void (*job)(void*), void* first, void* second) {
  HelperThread* helper = helper_.get();
  if (settings_.threads == 1 || !helper) {
    job(first);
    job(second);
    return;
  }
  helper->start(job, second);
  job(first);
  helper->wait();
}

void FieldSolver::load_single(const Beads& b) {
  const std::size_t n = b.size();
  for (auto* v : {&single_x_, &single_y_, &single_z_, &single_q_}) v->resize(n);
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
  far_.begin(b, step);
  load_single(b);
  double *fx = far_.fresh_x.data(), *fy = far_.fresh_y.data(), *fz = far_.fresh_z.data();
  if (split_) {  // the whole field first, the near part taken out below
    resize_all(n, all_x_, all_y_, all_z_);
    fx = all_x_.data();
    fy = all_y_.data();
    fz = all_z_.data();
  }
  HalfJob first{single_x_.data(), single_y_.data(), single_z_.data(), single_q_.data(), n, fx, fy, fz, 0, n};
  if (n < 256) {
    run_half(&first);
  } else {  // two halves of the targets, each E_i summed in the same order as on one thread
    HalfJob second = first;
    second.first = first.last = n / 2;
    run_split(run_half, &first, &second);
  }
  for (std::size_t i = 0; i < n; ++i) {  // undo the charge scaling
    fx[i] *= 1e-10;
    fy[i] *= 1e-10;
    fz[i] *= 1e-10;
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
}

void FieldSolver::refresh_near(const Beads& b, std::uint64_t step) {
  const std::size_t n = b.size();
  near_.begin(b, step);
  // a cell grid over the beads' bounding box, cells at least near_radius wide (wider when a bead far
  // from the rest would make the grid much larger than the bed)
  double lo[3] = {b.x[0], b.y[0], b.z[0]}, hi[3] = {b.x[0], b.y[0], b.z[0]};
  for (std::size_t i = 0; i < n; ++i) {
    lo[0] = std::min(lo[0], b.x[i]); hi[0] = std::max(hi[0], b.x[i]);
    lo[1] = std::min(lo[1], b.y[i]); hi[1] = std::max(hi[1], b.y[i]);
    lo[2] = std::min(lo[2], b.z[i]); hi[2] = std::max(hi[2], b.z[i]);
  }
  double h = near_outer_;
  int dims[3];
  for (int grow = 0;; ++grow) {
    double cells = 1;
    for (int d = 0; d < 3; ++d) {
      dims[d] = static_cast<int>((hi[d] - lo[d]) / h) + 1;
      cells *= dims[d];
    }
    if (cells <= std::max(4.0 * double(n), 4096.0)) break;
    h *= 1.5;
  }
  const int ncells = dims[0] * dims[1] * dims[2];
  // room for the largest grid allowed above, taken once: later refreshes allocate nothing
  const std::size_t most_cells = static_cast<std::size_t>(std::max(4.0 * double(n), 4096.0)) + 1;
  cell_start_.reserve(most_cells);
  cell_fill_.reserve(most_cells);
  cell_start_.assign(ncells + 1, 0);
  cell_of_.resize(n);
  sorted_.resize(n);
  std::vector<int>& of = cell_of_;  // the cell of bead i
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = std::min(dims[0] - 1, static_cast<int>((b.x[i] - lo[0]) / h));
    const int cy = std::min(dims[1] - 1, static_cast<int>((b.y[i] - lo[1]) / h));
    const int cz = std::min(dims[2] - 1, static_cast<int>((b.z[i] - lo[2]) / h));
    of[i] = cx + dims[0] * (cy + dims[1] * cz);
    ++cell_start_[of[i] + 1];
  }
  for (int c = 0; c < ncells; ++c) cell_start_[c + 1] += cell_start_[c];
  // spare entries for near_row's last block: finite, as masked lanes still multiply them by 0
  for (auto* v : {&sorted_x_, &sorted_y_, &sorted_z_, &sorted_q_}) v->assign(n + kNearLanes, 0.0f);
  cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) sorted_[cell_fill_[of[i]]++] = static_cast<int>(i);  // by index within a cell
  sorted_cell_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const int i = sorted_[k];
    sorted_x_[k] = static_cast<float>(b.x[i] - lo[0]);
    sorted_y_[k] = static_cast<float>(b.y[i] - lo[1]);
    sorted_z_[k] = static_cast<float>(b.z[i] - lo[2]);
    sorted_q_[k] = static_cast<float>(b.charge[i] * 1e10);
    sorted_cell_[k] = of[i];
  }
  NearJob first{sorted_x_.data(), sorted_y_.data(), sorted_z_.data(), sorted_q_.data(), cell_start_.data(),
                sorted_cell_.data(), sorted_.data(), dims[0], dims[1], dims[2], float(near_inner_),
                float(near_outer_), float(1.0 / (near_outer_ - near_inner_)), near_.fresh_x.data(),
                near_.fresh_y.data(), near_.fresh_z.data(), 0, n};
  NearJob second = first;
  second.first = first.last = n / 2;
  run_split(run_near, &first, &second);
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

void FieldSolver::add_moved_charge(const Beads& b, std::size_t j, double dq_far, double dq_near) {
  // the field of the charge moved on bead j since the refreshes, at today's positions, into the levels'
  // bases and into their sum
  const std::size_t n = b.size();
  const double* x = b.x.data();
  const double* y = b.y.data();
  const double* z = b.z.data();
  if (!split_) {
    add_point_charge(x, y, z, n, x[j], y[j], z[j], kCoulombConstant * dq_far, far_.base_x.data(),
                     far_.base_y.data(), far_.base_z.data(), total_base_x_.data(), total_base_y_.data(),
                     total_base_z_.data());
  } else {  // each part gets its share of the pair, and the charge moved since its own refresh
    add_point_charge_split(x, y, z, n, x[j], y[j], z[j], kCoulombConstant * dq_far, kCoulombConstant * dq_near,
                           near_inner_, 1.0 / (near_outer_ - near_inner_), far_.base_x.data(), far_.base_y.data(),
                           far_.base_z.data(), near_.base_x.data(), near_.base_y.data(), near_.base_z.data(),
                           total_base_x_.data(), total_base_y_.data(), total_base_z_.data());
  }
  ++moved_sources_;
}

void FieldSolver::add_moved_charges(const Beads& b) {
  const std::size_t n = b.size();
  if (far_.held_q.size() != n || far_.base_x.size() != n || total_base_x_.size() != n) return;
  if (split_ && (near_.held_q.size() != n || near_.base_x.size() != n)) return;
  const double* __restrict q = b.charge.data();
  double* __restrict held_far = far_.held_q.data();
  double* __restrict held_near = split_ ? near_.held_q.data() : held_far;
  double total = 0;
  for (std::size_t i = 0; i < n; ++i) total += std::fabs(q[i]);
  const double threshold = n ? settings_.charge_tolerance * total / double(n) : 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    const double dq_far = q[j] - held_far[j], dq_near = q[j] - held_near[j];
    const double biggest = std::max(std::fabs(dq_far), std::fabs(dq_near));
    if (biggest > 0 && biggest >= threshold) {
      add_moved_charge(b, j, dq_far, dq_near);
      held_far[j] = held_near[j] = q[j];
    }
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
  add_moved_charges(b);
  bool refreshed = true;
  if (far_.due(b, step)) refresh_all(b, step);
  else if (split_ && near_.due(b, step)) refresh_near(b, step);
  else refreshed = total_base_x_.size() != n;
  if (refreshed) combine(step);
  const double steps = double(step - total_since_);
  extrapolate(n, steps, total_base_x_.data(), total_slope_x_.data(), ex.data());
  extrapolate(n, steps, total_base_y_.data(), total_slope_y_.data(), ey.data());
  extrapolate(n, steps, total_base_z_.data(), total_slope_z_.data(), ez.data());
}

}  // namespace tribo
