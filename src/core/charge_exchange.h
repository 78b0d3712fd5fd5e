// Charge exchange at the contacts (docs/model.md §5) and the contact bookkeeping the analysis reports (§6):
// for each contact of a step, the area S and its change, the field E_c at the contact point (asked of the
// field), transfer or relaxation by the charging law, the walls' charge accounts and the collision
// counters. DemSystem hands it each Contact; nothing else moves charge.
#pragma once

#include <cstdint>

#include "core/applied_field.h"
#include "core/beads.h"
#include "core/charging.h"
#include "core/contact.h"
#include "core/field.h"

namespace tribo {

enum Wall : int { kPlate = 0, kSideWall = 1, kLid = 2, kWallCount = 3 };

// Contact types of the collision bookkeeping (docs/model.md §6): bead–bead, then one per wall.
enum ContactType : int { kBeadBead = 0, kBeadPlate = 1, kBeadSideWall = 2, kBeadLid = 3, kContactTypes = 4 };
inline ContactType wall_contact_type(int wall) { return static_cast<ContactType>(1 + wall); }

// Cumulative since the start (windows are differences of two snapshots). A collision is one
// contiguous overlap episode, counted when it begins.
struct CollisionCounters {
  std::uint64_t count[kContactTypes] = {};
  double impact_speed_sum[kContactTypes] = {};  // m/s, normal approach speed at first contact
  double transferred[kContactTypes] = {};       // C onto the bead (bead–bead: |Δq| moved between them)
  double relaxed[kContactTypes] = {};           // C onto the bead (bead–bead: |Δq| moved between them)
};

class ChargeExchange {
 public:
  // δc, K_r and the step from the configuration; `wall_potential` = (φ_box − φ_bead)/e, V: positive
  // charges a bead positive at a wall.
  void configure(const ChargingLaw& law, double wall_potential);

  // The contact's area this step into `area` (m², kept per contact between steps; 0 while apart) and
  // the collision counted when the episode begins. Returns ΔS = S(t) − S(t − dt), m².
  // Inline: the pair and wall loops call it at every contact of every step.
  double record_contact(const Contact& contact, double& area, ContactType type) {
    const double area_before = area;
    area = contact.area();
    if (area_before == 0) {
      ++counters_.count[type];
      counters_.impact_speed_sum[type] += contact.approach_speed();
    }
    return area - area_before;
  }

  // Transfer while S grows, relaxation while it shrinks, between beads i and j.
  void at_pair(Beads& beads, const FieldSolver& field, const PlateCharge& plate, const Contact& contact, int i,
               int j, double area_growth);
  // The same between a bead and wall `wall`, the wall's account taking what the bead gains, for its
  // contacts k in [first, last) in turn: bead[k]'s, its Contact contact_of(k), its ΔS growth[k] (m²). The
  // account and the sums ride in locals through the loop (each store to a bead's charge would reload
  // them from memory): the charged 8 g bed keeps ~700 wall contacts at every step.
  template <class ContactOf>
  void at_wall(Beads& beads, const FieldSolver& field, double plate_height, int wall, int first, int last,
               const int* bead, const double* growth, ContactOf contact_of);

  // The contacts of wall `wall` with every bead of a bed of n, computed side by side (DemSystem's side-wall
  // lanes): bead after bead, one touching (touching[i] != 0) whose episode began this step (fresh[i] != 0)
  // counted with its approach speed (m/s), and one whose area changed (growth[i] ≠ 0, m²) taking dq[i] (C)
  // from the wall's account, as record_contact and at_wall take them contact by contact (the same sums in
  // the same order); with `charging` off, the counts alone.
  void settle_wall_lanes(double* charge, int wall, int n, const double* touching, const double* fresh,
                         const double* speed, const double* growth, const double* dq, bool charging);
  double wall_potential() const { return wall_potential_; }  // V

  const double* wall_charge() const { return wall_charge_; }  // C: plate, side wall, lid
  PlateCharge plate(double plate_height) const { return {plate_height, wall_charge_[kPlate]}; }
  const CollisionCounters& counters() const { return counters_; }
  const ChargingLaw& law() const { return law_; }
  void reset();  // accounts and counters to zero

  // for checkpoints: the accounts with their Kahan compensation, and the counters
  double* wall_charge_accounts() { return wall_charge_; }
  double* wall_charge_compensation() { return wall_charge_error_; }
  const double* wall_charge_compensation() const { return wall_charge_error_; }
  CollisionCounters& counters() { return counters_; }

 private:
  ChargingLaw law_{};  // set by configure()
  double wall_potential_ = 0;  // V
  double wall_charge_[kWallCount] = {0, 0, 0};
  // Kahan compensation of the wall accounts: they take millions of tiny increments on a large total
  double wall_charge_error_[kWallCount] = {0, 0, 0};
  CollisionCounters counters_;
};

// What a bead gains at a wall, the wall's account `total` loses, every bit of it: a compensated (Kahan) sum,
// `error` its compensation, so that Σq + walls stays 0 to rounding over millions of tiny increments
inline void lose_to_bead(double& total, double& error, double gained) {
  const double add = -gained - error;
  const double sum = total + add;
  error = (sum - total) - add;
  total = sum;
}

template <class ContactOf>
void ChargeExchange::at_wall(Beads& beads, const FieldSolver& field, double plate_height, int wall, int first,
                             int last, const int* bead, const double* growth, ContactOf contact_of) {
  double* q = beads.charge.data();
  const ContactType type = wall_contact_type(wall);
  double wall_charge = wall_charge_[wall], error = wall_charge_error_[wall];
  double transferred = counters_.transferred[type], relaxed = counters_.relaxed[type];
  for (int k = first; k < last; ++k) {
    const int i = bead[k];
    double dq;
    if (growth[k] > 0) {
      // (the plate's account as it stands at this contact: the reference field reads it)
      const PlateCharge plate{plate_height, wall == kPlate ? wall_charge : wall_charge_[kPlate]};
      dq = law_.transfer(growth[k], wall_potential_, field.normal_at_wall_contact(beads, i, contact_of(k), plate));
      transferred += dq;
    } else if (growth[k] < 0) {
      dq = law_.relaxation(q[i], 0.0);  // a wall stands in the law as q_j = 0 (docs/model.md §5)
      relaxed += dq;
    } else {
      continue;
    }
    q[i] += dq;
    lose_to_bead(wall_charge, error, dq);
  }
  wall_charge_[wall] = wall_charge;
  wall_charge_error_[wall] = error;
  counters_.transferred[type] = transferred;
  counters_.relaxed[type] = relaxed;
}

}  // namespace tribo
