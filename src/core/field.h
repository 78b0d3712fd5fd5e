// The electrostatic field (docs/model.md §4) the simulation uses: at the bead centres for the Coulomb
// forces, and at a contact point for the charge exchange (§5). The reference path is the direct sum
// (direct_sum.h); the production path is the multi-rate solver below, with the near part of a large bed
// from near_field.h. The optional applied fields (applied_field.h) are part of it.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "core/applied_field.h"
#include "core/beads.h"
#include "core/charging.h"
#include "core/contact.h"
#include "core/direct_sum.h"
#include "core/field_settings.h"
#include "core/helper_thread.h"
#include "core/near_field.h"

namespace tribo {

// E_c · n̂ (V/m) at a bead's wall contact from the others' field at its centre (ex, ey, ez), the applied
// fields' part along n̂ and the bead's own k q/|c − x_i|² (`to_contact` = |c − x_i|, m), its products fused as
// written, so that the contact-by-contact path and DemSystem's side-wall lanes give the same bits
inline double wall_field_normal(double ex, double ey, double ez, double nx, double ny, double nz, double applied,
                                double charge, double to_contact) {
  const double others = std::fma(ez, nz, std::fma(ex, nx, ey * ny)) + applied;
  return others + kCoulombConstant * charge / (to_contact * to_contact);
}

// One rate of the multi-rate field: a part of E refreshed at once and extrapolated linearly in time
// between refreshes, plus the exact field of the charge moved since.
struct FieldLevel {
  std::vector<double> base_x, base_y, base_z;     // V/m: the last refresh, plus the charge moved since
  std::vector<double> slope_x, slope_y, slope_z;  // V/m per step: the motion's, from the last two refreshes
  std::vector<double> fresh_x, fresh_y, fresh_z;  // V/m: a refresh being made
  std::vector<double> held_q;                     // C, the charges the level holds
  std::vector<double> at_x, at_y, at_z;           // m, positions at the last refresh
  std::vector<double> velocity_x, velocity_y, velocity_z;  // m per step, from the last two refreshes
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
  // whether the beads `which` alone have left the extrapolation by more than the motion tolerance, in
  // due()'s RMS over all beads (the others counted as on it)
  bool left_by(const Beads& beads, const int* which, int count, std::uint64_t step) const;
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
  // The optional fields (a charged plate as a disc of the box's radius, an external field), off by default.
  void configure_applied(bool plate_disc, const std::array<double, 3>& external, double box_radius) {
    applied_.configure(plate_disc, external, box_radius);
  }
  // the time step, s: a re-based bead's line takes its velocity per step (0: no re-basing)
  void set_time_step(double seconds) { step_seconds_ = seconds; }
  // The field at step `step` for the current positions and charges.
  void update(const Beads& beads, std::uint64_t step);
  // E at step `step` for the `count` beads of `which` alone, by the linear extrapolation in time that
  // update() makes for all of them (the block stepper's active beads between two updates). The
  // reference path keeps its last direct sum.
  void extrapolate_some(const int* which, int count, std::uint64_t step);
  // The moved charges' field since the block stepper's flights began, as its flights take it (docs/physics.md):
  // per bead and component, P(n) = c0 + c1 n + c2 n² + c3 n³ (V/m·step², n the steps since the flights
  // began), so that the flight's field gains P''(n), its velocity (q/m) dt P'(n), its position (q/m) dt² P(n),
  // with no pass over the flights. A change δ (V/m) at `steps` steps into the flights adds δ (n − steps)²/2
  // to P; a change of the field's slope ρ (V/m per step) from there, ρ (n − steps)³/6.
  struct MovedMoments {
    double steps = 0;
    double* x[4] = {};  // c0..c3 of each component
    double* y[4] = {};
    double* z[4] = {};
  };
  // The charge moved on the `count` beads of `which` since the field last held it, added as update()
  // adds it (against the threshold of the last update): the contact partners of an active bead see it at
  // once, as on the fixed path; with `moments`, its field goes there too (and with re-basing on, where a
  // moved charge rides its bead, its field's rate).
  void add_moved_charges_of(const Beads& beads, const int* which, int count, std::uint64_t step,
                            const MovedMoments* moments = nullptr);
  // Whether the beads `which` have left the field's extrapolation in time by its motion tolerance, so
  // that update() would refresh at `step`: the block stepper's check of its active beads between its
  // updates (its flying beads stay near the extrapolation's straight lines; an impact throws an active
  // bead off them). True while a level has no slope yet (one sum since a reset), which holds E still:
  // the fixed path sums again within a few steps.
  bool left_extrapolation(const Beads& beads, const int* which, int count, std::uint64_t step) const;
  // The block stepper's re-basing between its updates, once its active beads have left the extrapolation:
  // when at most rebase_beads beads carry the misfit, they are re-based as update() would re-base them
  // (every bead's position at `step` in `beads`) and the field's extrapolation remade; false when more
  // would be needed (or re-basing is off), the field unchanged: then only an update will do.
  // With `moments`, the change of the field's extrapolation goes there too (its value now and its slope).
  bool rebase_between_updates(const Beads& beads, std::uint64_t step, const MovedMoments* moments = nullptr);
  // The extrapolation as arrays, E_i = base_i + steps × slope_i at `step` (V/m, V/m per step): for the
  // block stepper's flights, which restart under it. Null arrays on the reference path or before a sum.
  struct Linear {
    const double *base_x = nullptr, *base_y = nullptr, *base_z = nullptr;
    const double *slope_x = nullptr, *slope_y = nullptr, *slope_z = nullptr;
    double steps = 0;
  };
  Linear linear(std::uint64_t step) const {
    Linear l;
    if (settings_.reference || total_base_x_.size() != ex.size()) return l;
    l.base_x = total_base_x_.data();
    l.base_y = total_base_y_.data();
    l.base_z = total_base_z_.data();
    l.slope_x = total_slope_x_.data();
    l.slope_y = total_slope_y_.data();
    l.slope_z = total_slope_z_.data();
    l.steps = double(step - total_since_);
    return l;
  }
  // a count that moves on whenever the field's extrapolation changes: a sum, a re-basing, a moved charge
  std::uint64_t changes() const { return refreshes_ + near_refreshes_ + rebases_ + moved_sources_ + riding_sources_; }
  // the changes that went into MovedMoments as well (moved charges, riding charges, re-basings): those the
  // flights take without a restart
  std::uint64_t changes_in_moments() const { return changes_in_moments_; }
  void reset() {
    far_.have_one = far_.have_slope = near_.have_one = near_.have_slope = false;
    have_patch_ = false;
    far_.held_q.clear();
    near_.held_q.clear();
  }
  void set_reference(bool on) {
    settings_.reference = on;
    reset();
  }

  std::vector<double> ex, ey, ez;  // V/m, at the bead centres, from the bead charges

  // a moved charge waiting to be added: where it sits (m) and k dq for each level (V m)
  struct QueuedCharge {
    double x, y, z, kq_far, kq_near;
  };

  // E_c · n̂, V/m: the field along n̂ at the contact point c = x_i + (R_i − δ/2) n̂ of bead i with bead j
  // (j < 0: a wall), from every charge (i and j included) and the applied fields: what drives the transfer
  // (docs/model.md §5). Reference: the direct sum at c. Production: the others' field at x_i, from the
  // solver, stands for theirs at c, one radius away; the two bodies in contact, which dominate, are exact.
  double normal_at_contact(const Beads& beads, int i, int j, const Contact& contact, const PlateCharge& plate) const;
  // the same at a wall contact (j = −1); inline for the production field without an applied field, the
  // case of every step of a charged bed: E at the centre along n̂ plus i's own k q_i/|c − x_i|²
  double normal_at_wall_contact(const Beads& beads, int i, const Contact& contact, const PlateCharge& plate) const {
    if (settings_.reference || applied_.active()) return normal_at_contact(beads, i, -1, contact, plate);
    return production_wall_normal(beads, i, contact, 0.0);
  }
  // The applied fields at a point, V/m, added to e.
  void add_applied(double x, double y, double z, const PlateCharge& plate, double& ex, double& ey, double& ez) const {
    applied_.add(x, y, z, plate, ex, ey, ez);
  }
  bool applied_active() const { return applied_.active(); }
  bool reference() const { return settings_.reference; }
  std::uint64_t refreshes() const { return refreshes_; }            // all-pairs sums
  std::uint64_t near_refreshes() const { return near_refreshes_; }  // near parts (split beds)
  // beads whose moved charge was added to the bases alone (not riding its bead: the slopes unchanged)
  std::uint64_t moved_sources() const { return moved_sources_; }
  // every moved charge added, to the bases alone or riding its bead
  std::uint64_t moved_charges() const { return moved_sources_ + riding_sources_; }
  std::uint64_t rebases() const { return rebases_; }                // early refreshes by re-basing beads
  std::uint64_t rebased_beads() const { return rebased_beads_; }    // the beads they re-based
  bool split() const { return split_; }
  int threads() const { return settings_.threads; }
  const FieldSettings& settings() const { return settings_; }

 private:
  void refresh_all(const Beads& beads, std::uint64_t step);
  void extrapolate_all(std::uint64_t step);  // E at `step` for every bead by the extrapolation
  // the production field's E_c · n̂ at a wall contact, the applied fields' part given: the others' field at
  // the centre along n̂, then i's own k q_i/|c − x_i|²
  double production_wall_normal(const Beads& beads, int i, const Contact& contact, double applied) const {
    return wall_field_normal(ex[i], ey[i], ez[i], contact.nx, contact.ny, contact.nz, applied, beads.charge[i],
                             contact.to_contact);
  }
  void refresh_near(const Beads& beads, std::uint64_t step);
  // Re-basing (settings' rebase_beads): at an early refresh of a whole field, whether at most rebase_beads
  // beads carry its misfit, so that the rest's RMS misfit is within half the tolerance (the beads into
  // rebased_; on_clock: not once the sum on the clock is due); then those beads' new lines and their rows
  // and columns of the field, as a patch on the level
  bool pick_rebased(const Beads& beads, std::uint64_t step, bool on_clock);
  void rebase(const Beads& beads, std::uint64_t step);
  // re-basing is on, and the whole field has lines to ride on
  bool rebasing() const {
    return !split_ && settings_.rebase_beads > 0 && step_seconds_ > 0 && far_.have_slope &&
           far_.velocity_x.size() == total_base_x_.size();
  }
  // the patch (made zero if there is none) brought to `step`
  void patch_to(std::size_t n, std::uint64_t step);
  // with re-basing, the moved charge kq/k on bead j riding its line: its field into the bases, its rate into
  // the slopes, both into `moments` if given
  void add_riding_charge(const Beads& beads, std::size_t j, double kq, std::uint64_t step,
                         const MovedMoments* moments);
  void add_moved_charges(const Beads& beads, std::uint64_t step);
  void add_moved_charge(const Beads& beads, std::size_t j, double dq_far, double dq_near, std::uint64_t step,
                        const MovedMoments* moments = nullptr);
  // the moved charges queued by add_moved_charge, at once (their moments too, if given)
  void add_queued_charges(const Beads& beads, const MovedMoments* moments = nullptr);
  // bead j's charge change since the levels held it, added once it reaches `threshold` (C)
  void add_if_moved(const Beads& beads, std::size_t j, double threshold, std::uint64_t step,
                    const MovedMoments* moments = nullptr);
  void load_single(const Beads& beads);
  // the second thread for a sum over a bed of n beads, if it is to take half
  HelperThread* helper(std::size_t n) const {
    return settings_.threads > 1 && n >= static_cast<std::size_t>(settings_.thread_beads) ? helper_.get() : nullptr;
  }
  void combine(std::uint64_t step);
  double applied_normal(const Beads& beads, int i, const Contact& contact, const PlateCharge& plate) const;

  FieldSettings settings_;
  bool split_ = false;
  double near_inner_ = 0, near_outer_ = 0;  // m, the smoothstep's ends
  FieldLevel far_, near_;                   // without a split, far_ is the whole field
  NearField near_field_;                    // the near part's sums
  AppliedField applied_;
  // both levels' sum as one linear function of the step, E = base + (step − since) slope, remade at
  // every refresh: each step reads two arrays per component
  std::vector<double> total_base_x_, total_base_y_, total_base_z_, total_slope_x_, total_slope_y_, total_slope_z_;
  std::uint64_t total_since_ = 0;
  std::uint64_t refreshes_ = 0, near_refreshes_ = 0, moved_sources_ = 0;
  std::uint64_t riding_sources_ = 0;  // moved charges added riding their beads (re-basing on)
  std::uint64_t changes_in_moments_ = 0;
  // the extrapolation at a re-basing's step before it (V/m, V/m per step): for its change into the moments
  std::vector<double> before_x_, before_y_, before_z_, before_slope_x_, before_slope_y_, before_slope_z_;
  double moved_threshold_ = 0;  // C, the last add_moved_charges' threshold
  std::vector<QueuedCharge> queued_;  // (its capacity kept: at most one per bead)
  // the re-based beads' patch on the whole field since its last sum: E += patch + (step − patch_since) patch_slope
  std::vector<double> patch_x_, patch_y_, patch_z_;              // V/m
  std::vector<double> patch_slope_x_, patch_slope_y_, patch_slope_z_;  // V/m per step
  std::uint64_t patch_since_ = 0;
  bool have_patch_ = false;
  std::vector<int> rebased_;
  std::vector<double> misfit2_;  // m², each bead's from its line
  std::vector<int> misfit_order_;  // the beads, the largest misfits first
  double step_seconds_ = 0;      // s
  std::uint64_t rebases_ = 0, rebased_beads_ = 0;
  std::vector<float> single_x_, single_y_, single_z_, single_q_;  // the beads, for the sums
  std::vector<float> column_a_x_, column_a_y_, column_a_z_, column_b_x_, column_b_y_, column_b_z_;  // the sums' columns
  std::vector<double> all_x_, all_y_, all_z_;                     // V/m, the whole field at a refresh
  HelperHandle helper_;  // copies get a helper thread of their own
};

}  // namespace tribo
