// The charging law at a contact (docs/model.md §5): transfer while the contact area grows, relaxation while
// it shrinks. Pure functions of one contact and one step; ChargeExchange (charge_exchange.h) applies them.
#pragma once

#include <cmath>

namespace tribo {

constexpr double kVacuumPermittivity = 8.8541878128e-12;  // ε0, F/m
constexpr double kCoulombConstant = 1.0 / (4 * M_PI * kVacuumPermittivity);  // k, m/F
constexpr double kRelaxationStep = 1e-6;  // s, the step K_r is defined per

// No defaults here: δc and K_r come from the configuration (config/charging.yaml), the one place they live.
struct ChargingLaw {
  double tunnelling_distance;  // δc, m
  double relaxation_fraction;  // K_r per 1 µs
  double time_step;            // s

  // Δq_i for a contact area growing by `area_growth` (m²) between bodies with contact potential
  // (φ_j − φ_i)/e (V), in a field whose component along n̂ (from i toward j) is `field_normal` (V/m).
  double transfer(double area_growth, double contact_potential, double field_normal) const {
    // (the difference fused as written: near saturation it cancels, and DemSystem's side-wall lanes take
    // the same)
    return kVacuumPermittivity * area_growth / tunnelling_distance *
           std::fma(-field_normal, tunnelling_distance, contact_potential);
  }
  // Δq_i while the contact area shrinks (a wall has q_j = 0).
  double relaxation(double charge_i, double charge_j) const {
    return -relaxation_fraction * (time_step / kRelaxationStep) * (charge_i - charge_j);
  }
};

// q_sat = 4π ε0 R² Δφ/(e δc): where transfer at a wall stops, for a lone bead (first order in δ/R).
inline double saturation_charge(double radius, double contact_potential, double tunnelling_distance) {
  return 4 * M_PI * kVacuumPermittivity * radius * radius * contact_potential / tunnelling_distance;
}

}  // namespace tribo
