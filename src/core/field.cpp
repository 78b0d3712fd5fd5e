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

void FieldSolver::configure(bool reference, int refresh_interval, int threads, double charge_tolerance) {
  reference_ = reference;
  charge_tolerance_ = charge_tolerance;
  refresh_interval_ = refresh_interval < 1 ? 1 : refresh_interval;
  threads_ = threads < 1 ? 1 : (threads > 2 ? 2 : threads);
  // started here, once, so that no step ever starts a thread
  if (threads_ > 1 && !reference_) helper_.start();
  reset();
}

namespace {

struct HalfJob {
  const float *x, *y, *z, *q;
  std::size_t n;
  double *ex, *ey, *ez;
  std::size_t first, last;
};

void run_half(void* context) {
  const HalfJob* j = static_cast<const HalfJob*>(context);
  direct_field_single(j->x, j->y, j->z, j->q, j->n, j->ex, j->ey, j->ez, j->first, j->last);
}

}  // namespace

void FieldSolver::refresh(const Beads& b) {
  const std::size_t n = b.size();
  snap_q_.assign(b.charge.begin(), b.charge.end());  // the charges the refresh saw
  have_snapshot_ = true;
  std::swap(prev_x_, cur_x_);
  std::swap(prev_y_, cur_y_);
  std::swap(prev_z_, cur_z_);
  cur_x_.resize(n);
  cur_y_.resize(n);
  cur_z_.resize(n);
  // positions relative to the first bead: single precision keeps ~1e-9 m near the bed, not near the origin
  for (auto* v : {&single_x_, &single_y_, &single_z_, &single_q_}) v->resize(n);
  const double ox = n ? b.x[0] : 0, oy = n ? b.y[0] : 0, oz = n ? b.z[0] : 0;
  for (std::size_t i = 0; i < n; ++i) {
    single_x_[i] = static_cast<float>(b.x[i] - ox);
    single_y_[i] = static_cast<float>(b.y[i] - oy);
    single_z_[i] = static_cast<float>(b.z[i] - oz);
    single_q_[i] = static_cast<float>(b.charge[i] * 1e10);  // C × 1e10: clear of float's denormals
  }
  HalfJob all{single_x_.data(), single_y_.data(), single_z_.data(), single_q_.data(), n,
              cur_x_.data(), cur_y_.data(), cur_z_.data(), 0, n};
  HelperThread* helper = helper_.get();
  if (threads_ == 1 || !helper || n < 256) {
    run_half(&all);
  } else {
    // two halves of the targets, each E_i summed in the same order as on one thread
    HalfJob second = all, first = all;
    second.first = first.last = n / 2;
    helper->start(run_half, &second);
    run_half(&first);
    helper->wait();
  }
  for (std::size_t i = 0; i < n; ++i) {  // undo the charge scaling
    cur_x_[i] *= 1e-10;
    cur_y_[i] *= 1e-10;
    cur_z_[i] *= 1e-10;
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
  // The charges moved since the last refresh: when they add up to more than charge_tolerance of the
  // bed's charge, the far part is out of date in a way no extrapolation in time follows (a bed that
  // starts charging gains a third of its charge at each impact), so refresh now.
  bool charges_moved = false;
  // (no sooner than a third of the interval after the last: in a fresh run the charges move every step,
  // and a refresh every step is O(N²) per step)
  if (charge_tolerance_ > 0 && snap_q_.size() == n && step < next_refresh_ &&
      step >= last_refresh_step_ + std::max(1, refresh_interval_ / 3)) {
    double moved = 0, total = 0;
    const double* __restrict q = b.charge.data();
    const double* __restrict q0 = snap_q_.data();
    for (std::size_t i = 0; i < n; ++i) {
      moved += std::fabs(q[i] - q0[i]);
      total += std::fabs(q[i]);
    }
    charges_moved = moved > charge_tolerance_ * total;
  }
  if (step >= next_refresh_ || cur_x_.size() != n || charges_moved) {
    const bool same = have_snapshot_ && snap_q_.size() == n && prev_x_.size() == n && step > last_refresh_step_;
    previous_refresh_step_ = last_refresh_step_;
    refresh(b);
    // extrapolate from two refreshes of the same beads; after a refresh the charges forced, constant
    // (the slope would carry the charge jump on)
    have_previous_ = same && !charges_moved && !forced_last_;
    forced_last_ = charges_moved;
    last_refresh_step_ = step;
    next_refresh_ = step + refresh_interval_;
  }
  // linear extrapolation from the last two refreshes (constant after a gap or a forced refresh)
  const double a = have_previous_ ? double(step - last_refresh_step_) / double(last_refresh_step_ - previous_refresh_step_)
                                  : 0.0;
  double* __restrict fx = ex.data();
  double* __restrict fy = ey.data();
  double* __restrict fz = ez.data();
  const double* __restrict cx = cur_x_.data();
  const double* __restrict cy = cur_y_.data();
  const double* __restrict cz = cur_z_.data();
  const double* __restrict px = have_previous_ ? prev_x_.data() : cx;
  const double* __restrict py = have_previous_ ? prev_y_.data() : cy;
  const double* __restrict pz = have_previous_ ? prev_z_.data() : cz;
  for (std::size_t i = 0; i < n; ++i) {
    fx[i] = cx[i] + a * (cx[i] - px[i]);
    fy[i] = cy[i] + a * (cy[i] - py[i]);
    fz[i] = cz[i] + a * (cz[i] - pz[i]);
  }
}

}  // namespace tribo
