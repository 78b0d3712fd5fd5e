#include "core/charge_exchange.h"

#include <cmath>

namespace tribo {

void ChargeExchange::configure(const ChargingLaw& law, double wall_potential) {
  law_ = law;
  wall_potential_ = wall_potential;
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
