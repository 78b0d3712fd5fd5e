// The vibrated bed (docs/model.md): beads in a box moving with the shaker (§1, §3), Hertz–Mindlin contacts
// (§2, contact_law.h), the field (§4, field.h) and the charge exchange at contacts (§5–6,
// charge_exchange.h), advanced by velocity Verlet. DemSystem holds the state and runs the step; each law
// lives in its own file. No ROS here.
#pragma once

#include <array>
#include <cstdint>
#include <iosfwd>
#include <vector>

#include "core/beads.h"
#include "core/charge_exchange.h"
#include "core/config.h"
#include "core/contact.h"
#include "core/contact_law.h"
#include "core/field.h"
#include "core/neighbour_list.h"
#include "core/shaker.h"

namespace tribo {

// The box: a plate at z_p(t), a coaxial cylinder and an optional lid, all moving with the plate.
struct Box {
  double radius = 0.025;     // m, inner radius of the side wall
  bool lid_enabled = false;
  double lid_height = 0.03;  // m above the plate's mean position
  double side_contact_radius = 0;  // m, the side wall's curvature in its contact law (0: flat)
};

// The deepest contact of the last force computation, for the step guards (step_guard.h).
struct DeepestContact {
  double overlap_fraction = 0;  // δ over the smaller diameter (a wall: over the bead's)
  int bead = -1;
  int other_bead = -1;  // −1: a wall
  int wall = -1;        // Wall, when other_bead is −1
};

// What the drift of the last step saw, for the step guards: a sum of the new positions and the velocities
// (finite only if each is), the lowest and highest bead centre (m) and the largest x² + y² (m²).
struct DriftSurvey {
  double finite_sum = 0;
  double z_min = 0, z_max = 0, r2_max = 0;
};

// Per-bead state of the contact with each wall (a bead touches each wall at most once).
struct WallSlots {
  std::array<std::vector<double>, kWallCount> xi_x, xi_y, xi_z;  // tangential spring, m
  std::array<std::vector<double>, kWallCount> contact_area;      // S at the last step, m²
  void resize(std::size_t n);
};

// The block stepper's plan for one flight interval (integration.stepper: block; block_stepper.cpp). From
// `start` to `end` (steps), the active beads, those touching something or that could within the interval,
// step at every time step through the same kernel as the fixed path; the others fly in closed form from
// their state at `start` under their held acceleration, and are brought to the current step on demand.
struct FlightPlan {
  bool valid = false;
  // every bead active (the plan's share of active beads reached block_dense_share): until `end` the whole
  // bed steps as on the fixed path, no flights
  bool dense = false;
  // the steps' kicks, drifts, gravity and q E run over every bead, the flying ones masked, not over the
  // active list (the plan's share of active beads reached block_masked_share)
  bool masked = false;
  std::uint64_t start = 0, end = 0;      // steps
  // the flying beads' closed forms run from `flights_start`: the interval's start, or the last step at
  // which they restarted under a field whose slope changed (beads re-based), every flight from its state
  // then
  std::uint64_t flights_start = 0;  // steps
  // the field solver's changes() the flights follow that did not go into their moments: when it moves on,
  // the flights restart
  std::uint64_t other_changes = 0;
  std::vector<unsigned char> active;     // per bead
  std::vector<int> active_beads;         // ascending
  std::vector<int> pair_slots;           // list slots that may touch in the interval (both beads active)
  std::vector<double> x0, y0, z0;        // m, every bead at `start`; flying beads at `flights_start`
  std::vector<double> vx0, vy0, vz0;     // m/s, flying beads at `flights_start`
  std::vector<double> ax, ay, az;        // m/s², flying beads' acceleration then (gravity and field)
  std::vector<double> jx, jy, jz;        // m/s³, its rate of change: the field's extrapolation in time
  std::vector<double> ex0, ey0, ez0;     // V/m, the field then (charging on)
  std::vector<double> field_slope_x, field_slope_y, field_slope_z;  // V/m per step, its extrapolation's
  // The field's changes at each flying bead since `flights_start` (charging on): the moved charges' fields
  // δ_k from their steps n_k on, and (re-basing on) the changes ρ_k of its slope, twice integrated over the
  // steps: P(n) = Σ δ_k (n − n_k)²/2 + Σ ρ_k (n − n_k)³/6 = c0 + c1 n + c2 n² + c3 n³ (V/m·step²), kept as
  // its coefficients c0..c3 (FieldSolver::MovedMoments). The flight takes its field + P''(n), its velocity
  // + (q/m) dt P'(n), its position + (q/m) dt² P(n).
  std::vector<double> moved_x[4], moved_y[4], moved_z[4];
  std::vector<double> q_over_m;          // C/kg, at `start`, for the restarts
  std::vector<double> flying;            // per bead, 1 flying, 0 active (a mask the restarts vectorise with)
  std::vector<double> reach;             // m, how far an active bead may move before the plan is remade
  std::vector<unsigned char> touching;   // per bead, in a contact at `start`
  std::vector<double> v_bound, a_bound;  // m/s, m/s²: the bounds its reach is made of
  DriftSurvey flying_survey;             // the flying beads at `start`, for the step guards
  bool view_stale = false;               // the flying beads' entries in Beads are not at the current step
  std::uint64_t active_bead_steps = 0, bead_steps = 0, plans = 0, early_ends = 0;  // statistics
  // the bead-steps of beads in a contact at their plan's start, counted to the plan's end (statistics: about
  // the part of active_bead_steps that a contact keeps on the 1 µs level whatever the plan)
  std::uint64_t touching_bead_steps = 0;
  std::uint64_t dense_plans = 0;  // the plans that stepped the whole bed
  std::uint64_t masked_plans = 0;  // the plans whose loops ran masked
  int touching_count = 0;  // beads in a contact at `start`
  std::uint64_t field_ends = 0;  // the early ends because active beads left the field's extrapolation
  std::uint64_t field_rebases = 0;  // the times a few active beads were re-based in the field instead
  std::uint64_t flight_restarts = 0;  // the times the flights restarted under a changed field

  // the statistics of one step of the bed's `beads`, `active` of them on the fine level
  void count_step(std::size_t active, std::size_t beads) {
    active_bead_steps += active;
    touching_bead_steps += static_cast<std::uint64_t>(touching_count);
    bead_steps += beads;
  }
};

class DemSystem {
 public:
  explicit DemSystem(const RigConfig& config);

  // Bed building: beads added between steps start with no contact history.
  void add_bead(double x, double y, double z, double radius);
  void reset_contacts();  // forget all contact history (e.g. after moving beads by hand)

  // One velocity-Verlet step of dt: half kick, drift, the plate to t + dt, the forces of the new state
  // (compute_forces), half kick. (On the fixed path the last half kick is made with the next step's first,
  // in one pass, or when the beads are looked at: every view of them is of the whole step.)
  void step();
  void run(std::uint64_t steps) {
    for (std::uint64_t s = 0; s < steps; ++s) step();
  }
  // From the next step on, the fixed stepper (block_steps 0) or the block stepper with flights of up to
  // `block_steps` steps (a power of two): the same state goes on on the other path (tribo_collide
  // --fixed-until compares the two from one pre-contact state).
  void set_block_steps(int block_steps);

  // The beads at the current step. The block stepper keeps beads in flight elsewhere and writes them
  // here on demand: the const view brings them to now; the mutable one also ends the flights, since the
  // caller may change them. So fetch them again after stepping: a reference kept over steps sees beads in
  // flight where they were.
  Beads& beads() {
    end_flights();
    return beads_;
  }
  const Beads& beads() const {
    sync_view();
    return beads_;
  }
  const std::vector<double>& radii() const { return beads_.radius; }  // m (never stale: no sync_view())
  const ShakerMotion& shaker() const { return shaker_; }
  // A drive (ShakerMotion::apply) between steps. It acts from the next step on: the forces of this
  // instant stay those of the drive before it, since computing them again at the same positions would
  // advance every contact's tangential spring a second time.
  void apply_drive(const ShakerDrive& drive);
  // The whole motion replaced (bed building: the rest state, then the first drive), the same way.
  void set_shaker(const ShakerMotion& motion);
  const Box& box() const { return box_; }
  const NeighbourList& neighbours() const { return neighbours_; }
  const WallSlots& wall_slots() const { return wall_slots_; }

  double time() const { return time_; }      // s, sim time
  void set_time(double t);                   // s; the plate follows the shaker at the new time
  double time_step() const { return dt_; }
  std::uint64_t step_count() const { return steps_; }
  double gravity() const { return gravity_; }
  PlateState plate() const { return plate_; }

  // Charging (docs/model.md §5) and the field (§4)
  bool charging_enabled() const { return charging_; }
  const double* wall_charge() const { return exchange_.wall_charge(); }  // C, plate, side wall, lid accounts
  void set_charging(bool on) {
    end_flights();
    charging_ = on;
    forces_current_ = false;
  }
  // Switches the field between the reference path (direct sum every step and at every contact) and
  // the production path, between steps (the bench times the reference on a warmed-up bed).
  void set_reference_field(bool on);
  // Every bead to q0, the wall accounts and collision counters to zero (the state at t = 0, §8).
  void reset_charges(double initial_charge);
  double bead_charge() const;                                 // C, Σ q_i
  const CollisionCounters& collisions() const { return exchange_.counters(); }
  const FieldSolver& field() const { return field_; }
  FieldSolver& field() { return field_; }
  const ChargingLaw& charging_law() const { return exchange_.law(); }
  // The optional fields (plate disc, external) at a point, V/m, added to e; for tests and the tools.
  void add_applied_field(double x, double y, double z, double& ex, double& ey, double& ez) const {
    field_.add_applied(x, y, z, exchange_.plate(plate_.displacement), ex, ey, ez);
  }

  // The full state (time, beads, charges, wall accounts, collision counters, contact history, drives)
  // as text, and back: a run restored from it continues as the saved one would have, bit for bit with
  // mechanics only (on the block stepper, when saved between plans: !mid_plan()); with charging the
  // production field restarts its extrapolation (within its error bound of the uninterrupted run).
  // restore() throws std::runtime_error on a malformed checkpoint.
  void save(std::ostream& out) const;
  void restore(std::istream& in);

  double kinetic_energy() const;           // J, translational + rotational
  double potential_energy() const;         // J, gravitational, relative to z = 0
  double rms_speed() const;                // m/s

  const DeepestContact& deepest_contact() const { return deepest_; }
  // The whole bed meets the side wall in lanes at the steps where a quarter of it or more are the side
  // wall's candidates (on, the default), or contact by contact at every step (off: the reference the
  // tests hold the lanes to); and the steps it did so in lanes.
  void set_side_wall_lanes(bool on) { side_lanes_allowed_ = on; }
  std::uint64_t side_wall_lane_steps() const { return side_lane_steps_; }
  // The block stepper's plan and statistics (share of bead-steps on the fine level, plans made).
  bool block_stepping() const { return block_steps_ > 0; }
  // A block-stepper plan is under way (at most block_steps steps from its start): a save now resumes to
  // rounding, the restored run planning afresh from here; a save between plans resumes bit for bit.
  bool mid_plan() const { return block_steps_ > 0 && plan_.valid; }
  const FlightPlan& flight_plan() const { return plan_; }
  // The field E each bead steps with at the current step, V/m (charging on): the field solver's on the
  // fixed path and for the block stepper's active beads; a flying bead's, the one its flight follows (the
  // field at the flight's start moving on by its extrapolation then). For the error measures.
  void stepping_field(std::vector<double>& ex, std::vector<double>& ey, std::vector<double>& ez) const;
  // the drift survey of the last step, when it is of the current state (no step since a restore or a
  // change by hand is known here: the guards then scan the beads themselves)
  const DriftSurvey* drift_survey() const { return survey_step_ == steps_ && steps_ > 0 ? &survey_ : nullptr; }

  // Material-pair constants, for tests and the tools.
  const ContactConstants& bead_bead() const { return bead_bead_; }
  const ContactConstants& bead_wall() const { return bead_wall_; }

 private:
  void step_fixed();
  // block_stepper.cpp: one time step of the active beads; the plan made at need and ended at its end
  void step_block();
  void begin_flights();
  void end_flights();      // every bead to the current step with its forces and field, the plan ended
  void end_flights_before_forces();  // every bead to the current step, the plan ended: all forces follow
  void flying_forces_to_now();       // the flying beads' forces and field entries of the current step
  // the flying beads' forces of the current step into fx, fy, fz (N; the others' entries left as they are),
  // when they differ from their flights' start (a plan under way, charging): false, and nothing written, if not
  bool flying_forces_of_now(std::vector<double>& fx, std::vector<double>& fy, std::vector<double>& fz) const;
  void sync_view() const;  // the flying beads' entries in Beads to the current step
  void restart_flights();  // every flight from its state now, under the field solver's field now
  // the flights from now follow the field's slope as it is (its count of changes other than moved charges)
  void follow_field();
  void active_forces();    // the forces on the active beads, at a step inside a plan
  FieldSolver::MovedMoments flight_moments();  // the plan's moments, as the field solver adds to them
  void compute_forces();
  void gravity_forces();  // §1: F = m g, torques zero
  // §2 and §5–6 at every bead–bead contact, of all the list's slots or the `count` slots of `listed`
  void pair_contacts(const int* listed = nullptr, int count = 0);
  // the same at the plate, the side wall and the lid, for every bead or the `count` beads of `which`
  void wall_contacts(const int* which = nullptr, int count = -1);
  // the side wall's part of wall_contacts for the whole bed, every bead side by side
  void side_wall_in_lanes();
  // bead i (radius m) overlapping wall `wall` by `overlap` (m), into the deepest contact so far: without a
  // division at every contact (a report, not the law)
  void note_wall_depth(int i, double radius, double overlap, int wall) {
    if (overlap > deepest_.overlap_fraction * (2 * radius)) {
      const double fraction = overlap / (2 * radius);
      if (fraction > deepest_.overlap_fraction) deepest_ = {fraction, i, -1, wall};
    }
  }
  void coulomb_forces();  // §4: F = q E at the centres
  // a contact's force on bead i (and −F on j) and the torques R n̂ × F_t on both, the same sense
  void add_pair_force(int i, int j, const Contact& contact, const ContactForce& force);

  mutable Beads beads_;  // mutable: sync_view() writes the flying beads' current state (and a pending kick) into it
  Box box_;
  ShakerMotion shaker_;
  NeighbourList neighbours_;
  WallSlots wall_slots_;
  ContactConstants bead_bead_, bead_wall_;
  double dt_, gravity_, skin_;
  double bead_density_;  // kg/m^3
  double max_radius_;    // m, sets the neighbour cut-off
  bool lists_current_ = false;
  std::vector<int> candidates_;  // pair slots that touch, found per step (reused, grows only)
  // the wall contacts of a step, solved as one batch: for each wall the beads that touch it now or touched
  // it at the last step, then of those touching (wall after wall) each one's bead and its area's growth (m²)
  ContactBatch wall_batch_;
  std::vector<int> wall_candidates_, wall_batch_beads_;
  std::vector<double> wall_area_growth_;
  std::vector<int> wall_flags_;  // per wall and bead: a candidate of wall_contacts' pass 1 (0 or 1)
  // side_wall_in_lanes' results per bead: touching, its episode begun (1 or 0), approach speed (m/s),
  // overlap (m), area growth (m²), charge moved (C)
  struct SideWallLanes {
    std::vector<double> touching, fresh, speed, depth, growth, dq;
  };
  SideWallLanes side_lanes_;
  bool side_lanes_allowed_ = true;
  std::uint64_t side_lane_steps_ = 0;
  bool charging_ = false;
  FieldSolver field_;
  ChargeExchange exchange_;  // the charge moved at contacts, the wall accounts, the collision counters
  DeepestContact deepest_;
  DriftSurvey survey_;
  std::uint64_t survey_step_ = 0;
  double time_ = 0;
  std::uint64_t steps_ = 0;
  PlateState plate_;
  bool forces_current_ = false;
  // The fixed step's last half kick not yet made: v is v(t − dt/2), the forces F(t). The next step makes it
  // together with its own first half kick, in one pass over the beads (each bead the same two additions,
  // in order); a look at the beads (sync_view) makes it first.
  mutable bool kick_pending_ = false;
  void settle_kick() const;  // the pending half kick, if any, now
  int block_steps_ = 0;  // the block stepper's longest flight, steps; 0: the fixed stepper
  double block_dense_share_ = 0;  // a plan with this share of active beads steps them all (0: never)
  double block_masked_share_ = 0;  // a plan with this share runs its loops masked (0: never)
  // within a plan, the flights restart on moved charges once they reach this × the bed's mean |q| (0: at each)
  mutable FlightPlan plan_;
};

}  // namespace tribo
