#include "core/charge_exchange.h"

#include <cmath>

namespace tribo {

void ChargeExchange::configure(const ChargingLaw& law, double wall_potential) {
  law_ = law;
  wall_potential_ = wall_potential;
}

void ChargeExchange::settle_wall_lanes(double* q, int wall, int n, const double* touching, const double* fresh,
                                       const double* speed, const double* growth, const double* dq, bool charging) {
  const ContactType type = wall_contact_type(wall);
  std::uint64_t count = counters_.count[type];
  double speed_sum = counters_.impact_speed_sum[type];
  double wall_charge = wall_charge_[wall], error = wall_charge_error_[wall];
  double transferred = counters_.transferred[type], relaxed = counters_.relaxed[type];
  for (int i = 0; i < n; ++i) {
    if (touching[i] == 0) continue;
    if (fresh[i] != 0) {
      ++count;
      speed_sum += speed[i];
    }
    if (!charging || growth[i] == 0) continue;
    (growth[i] > 0 ? transferred : relaxed) += dq[i];
    q[i] += dq[i];
    lose_to_bead(wall_charge, error, dq[i]);
  }
  counters_.count[type] = count;
  counters_.impact_speed_sum[type] = speed_sum;
  wall_charge_[wall] = wall_charge;
  wall_charge_error_[wall] = error;
  counters_.transferred[type] = transferred;
  counters_.relaxed[type] = relaxed;
}

void ChargeExchange::at_pair(Beads& beads, const FieldSolver& field, const PlateCharge& plate,
                             const Contact& contact, int i, int j, double area_growth) {
  double* q = beads.charge.data();
  double dq;
  if (area_growth > 0) {
    // glass–glass: no contact potential, the field at c alone drives the transfer
    dq = law_.transfer(area_growth, 0.0, field.normal_at_contact(beads, i, j, contact, plate));
    counters_.transferred[kBeadBead] += std::abs(dq);
  } else if (area_growth < 0) {
    dq = law_.relaxation(q[i], q[j]);
    counters_.relaxed[kBeadBead] += std::abs(dq);
  } else {
    return;
  }
  q[i] += dq;
  q[j] -= dq;
}

void ChargeExchange::reset() {
  for (int w = 0; w < kWallCount; ++w) wall_charge_[w] = wall_charge_error_[w] = 0;
  counters_ = CollisionCounters();
}

}  // namespace tribo
