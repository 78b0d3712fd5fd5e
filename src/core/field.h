// The electrostatic field of the bead charges (docs/model.md §4): point charges, all pairs, no cut-off.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/beads.h"
#include "core/field_settings.h"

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

// One rate of the multi-rate field: a part of E refreshed at once and extrapolated linearly in time
// between refreshes, plus the exact field of the charge moved since.
struct FieldLevel {
  std::vector<double> base_x, base_y, base_z;     // V/m: the last refresh, plus the charge moved since
  std::vector<double> slope_x, slope_y, slope_z;  // V/m per step: the motion's, from the last two refreshes
  std::vector<double> fresh_x, fresh_y, fresh_z;  // V/m: a refresh being made
  std::vector<double> held_q;                     // C, the charges the level holds
  std::vector<double> at_x, at_y, at_z;           // m, positions at the last refresh
  std::vector<double> pace_x, pace_y, pace_z;     // m per step, their change between the last two
  std::uint64_t last = 0, next = 0;               // steps
  bool have_one = false, have_slope = false;
  int interval = 1;
  double motion_tolerance = 0;  // m

  // the refresh is due: its interval is up, or the beads have left the extrapolation by more than the
  // motion tolerance (an impact reverses velocities within a few steps)
  bool due(const Beads& beads, std::uint64_t step) const;
  // a refresh at `step`: begin() records the positions and charges, the caller fills fresh_*, finish()
  // makes it the base. The slope runs from the old base (the last refresh plus the charge moved since:
  // today's charges at the old positions) to the fresh one, so it is the motion's alone.
  void begin(const Beads& beads, std::uint64_t step);
  void finish(std::uint64_t step);
};

// The field the simulation uses. Reference mode: the direct sum every step. Production mode (multi-rate):
// - the direct sum over all pairs (single precision, on one thread or two) every `refresh_interval`
//   steps and early when the beads leave its linear extrapolation, which follows the motion in between;
// - in a large bed, the same for the near part alone (pairs within `near_radius`, from a cell grid),
//   while the slowly changing far part is refreshed every `far_interval` steps;
// - on top, the exact field of the charge moved since the refreshes, added bead by bead once a bead's
//   change exceeds `charge_tolerance` of the bed's mean |q| (no extrapolation in time follows a bed
//   that starts charging: it gains a good part of its charge at one impact).
// Each E_i is summed in one fixed order: one thread or two give the same field.
class FieldSolver {
 public:
  void configure(const FieldSettings& settings);
  // The field at step `step` for the current positions and charges.
  void update(const Beads& beads, std::uint64_t step);
  void reset() {
    far_.have_one = far_.have_slope = near_.have_one = near_.have_slope = false;
    far_.held_q.clear();
    near_.held_q.clear();
  }
  void set_reference(bool on) {
    settings_.reference = on;
    reset();
  }

  std::vector<double> ex, ey, ez;  // V/m, at the bead centres
  std::uint64_t refreshes() const { return refreshes_; }            // all-pairs sums
  std::uint64_t near_refreshes() const { return near_refreshes_; }  // near parts (split beds)
  std::uint64_t moved_sources() const { return moved_sources_; }    // beads whose moved charge was added
  bool split() const { return split_; }
  int threads() const { return settings_.threads; }
  const FieldSettings& settings() const { return settings_; }

 private:
  void refresh_all(const Beads& beads, std::uint64_t step);
  void refresh_near(const Beads& beads, std::uint64_t step);
  void add_moved_charges(const Beads& beads);
  void add_moved_charge(const Beads& beads, std::size_t j, double dq_far, double dq_near);
  void load_single(const Beads& beads);
  void run_split(void (*job)(void*), void* first, void* second);
  void combine(std::uint64_t step);

  FieldSettings settings_;
  bool split_ = false;
  double near_inner_ = 0, near_outer_ = 0;  // m, the smoothstep's ends
  FieldLevel far_, near_;                   // without a split, far_ is the whole field
  // both levels' sum as one linear function of the step, E = base + (step − since) slope, remade at
  // every refresh: each step reads two arrays per component
  std::vector<double> total_base_x_, total_base_y_, total_base_z_, total_slope_x_, total_slope_y_, total_slope_z_;
  std::uint64_t total_since_ = 0;
  std::uint64_t refreshes_ = 0, near_refreshes_ = 0, moved_sources_ = 0;
  std::vector<float> single_x_, single_y_, single_z_, single_q_;  // the beads, for the sums
  std::vector<double> all_x_, all_y_, all_z_;                     // V/m, the whole field at a refresh
  // the near part's cell grid: beads sorted by cell (x fastest), each cell's first sorted bead
  std::vector<int> cell_start_, cell_fill_, cell_of_, sorted_, sorted_cell_;
  std::vector<float> sorted_x_, sorted_y_, sorted_z_, sorted_q_;
  HelperHandle helper_;  // copies get a helper thread of their own
};

}  // namespace tribo
