// The electrostatic field of the bead charges (MODEL.md §4): point charges, all pairs, no cut-off.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/beads.h"

namespace tribo {

// Reference: E_i = k Σ_{j≠i} q_j (x_i − x_j)/|x_i − x_j|³ for every bead, by direct summation.
// `first`..`last` selects the beads i to compute (for splitting the work); sources are all beads.
void direct_field(const Beads& beads, double* ex, double* ey, double* ez, std::size_t first, std::size_t last);
void direct_field(const Beads& beads, double* ex, double* ey, double* ez);

// The same sum in single precision (16 lanes), for the production path's refreshes: its rounding
// (about 1e-6 of |E|) is far below MODEL.md's 1e-3 bound, and it runs twice as fast. Positions and
// charges come in as float arrays of n beads; E goes out in double.
void direct_field_single(const float* x, const float* y, const float* z, const float* q, std::size_t n, double* ex,
                         double* ey, double* ez, std::size_t first, std::size_t last);

// E at a point from all beads except `skip_a` and `skip_b` (−1: none).
void field_at_point(const Beads& beads, double x, double y, double z, long skip_a, long skip_b, double& ex,
                    double& ey, double& ez);

// Runs one job on a second thread, started once and reused: a refresh every few steps must not start a
// thread (that allocates) nor pay its start-up.
class HelperThread {
 public:
  using Job = void (*)(void* context);
  HelperThread();
  ~HelperThread();
  HelperThread(const HelperThread&) = delete;
  HelperThread& operator=(const HelperThread&) = delete;
  void start(Job job, void* context);  // returns at once; the job runs on the helper
  void wait();                         // until the job started last has finished

 private:
  struct State;
  State* state_;
};

// Owns a HelperThread, if any; a copy gets a helper of its own (a thread cannot be shared), so that
// the classes holding one can keep their default copies.
class HelperHandle {
 public:
  HelperHandle() = default;
  HelperHandle(const HelperHandle& o) : thread_(o.thread_ ? std::make_unique<HelperThread>() : nullptr) {}
  HelperHandle& operator=(const HelperHandle& o) {
    if (this != &o && bool(o.thread_) != bool(thread_)) thread_ = o.thread_ ? std::make_unique<HelperThread>() : nullptr;
    return *this;
  }
  HelperHandle(HelperHandle&&) noexcept = default;
  HelperHandle& operator=(HelperHandle&&) noexcept = default;
  void start() {
    if (!thread_) thread_ = std::make_unique<HelperThread>();
  }
  HelperThread* get() const { return thread_.get(); }

 private:
  std::unique_ptr<HelperThread> thread_;
};

// The field the simulation uses. Reference mode: the direct sum every step. Production mode (multi-rate):
// the direct sum over all pairs (single precision, on one thread or two) every `refresh_interval` steps,
// and early when the charges have moved by more than `charge_tolerance` of the bed's since the last
// one; linearly extrapolated in between from the last two refreshes (constant after an early one: its
// slope would carry a charge jump on). Each E_i is summed in one fixed order: one thread or two give
// the same field.
class FieldSolver {
 public:
  // charge_tolerance: refresh early once the charge moved since the last refresh exceeds this fraction
  // of the bed's (Σ|Δq_i| > tol Σ|q_i|); 0: never early
  void configure(bool reference, int refresh_interval, int threads, double charge_tolerance = 0);
  // The field at step `step` for the current positions and charges.
  void update(const Beads& beads, std::uint64_t step);
  void reset() { have_previous_ = false; have_snapshot_ = false; next_refresh_ = 0; }
  void set_reference(bool on) {
    reference_ = on;
    reset();
  }

  std::vector<double> ex, ey, ez;  // V/m, at the bead centres
  std::uint64_t refreshes() const { return refreshes_; }
  int threads() const { return threads_; }

 private:
  void refresh(const Beads& beads);

  bool reference_ = true;
  int refresh_interval_ = 1, threads_ = 1;
  bool have_previous_ = false, have_snapshot_ = false;
  std::uint64_t next_refresh_ = 0, last_refresh_step_ = 0, previous_refresh_step_ = 0, refreshes_ = 0;
  bool forced_last_ = false;
  double charge_tolerance_ = 0;
  std::vector<double> cur_x_, cur_y_, cur_z_, prev_x_, prev_y_, prev_z_;  // refreshed fields, V/m
  std::vector<double> snap_q_;                                            // charges at the last refresh
  std::vector<float> single_x_, single_y_, single_z_, single_q_;           // the beads, for the sum
  HelperHandle helper_;  // copies get a helper thread of their own
};

}  // namespace tribo
