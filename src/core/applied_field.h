// Fields not of the beads (docs/model.md §4, optional, off by default): the field of the charge on the plate,
// taken as a uniform disc of the box's radius at the plate's position, and an external uniform field.
#pragma once

#include <array>
#include <vector>

namespace tribo {

// The field of a uniformly charged disc of radius R and surface charge σ, in units of σ/(2ε0), as a
// function of ρ = r/R and ζ = h/R (h above the disc). Tabulated once by integrating rings (whose field
// is closed-form in complete elliptic integrals) and interpolated bilinearly; beyond the table, the
// point-charge field of the whole disc.
class DiscField {
 public:
  DiscField();
  // Radial and axial components (units of σ/(2ε0)) at (ρ, ζ ≥ 0); below the disc, mirror ζ → −ζ.
  void at(double rho, double zeta, double& radial, double& axial) const;
  // The same by direct ring integration (no table): the table's own reference, for tests.
  static void integrate(double rho, double zeta, double& radial, double& axial);

  static constexpr double kRhoMax = 1.2;  // table covers 0 ≤ ρ ≤ kRhoMax ...
  static constexpr double kSMax = 3.0;    // ... and ζ = s², 0 ≤ s ≤ kSMax (ζ ≤ 9)

 private:
  static constexpr int kRho = 61, kS = 121;
  std::vector<double> radial_, axial_;  // [s][rho]
};

// The plate as a source of the disc field: its height and its charge account.
struct PlateCharge {
  double height = 0;  // m
  double charge = 0;  // C
};

// E at a point from the optional fields: the external E0 plus, when enabled, the plate disc.
class AppliedField {
 public:
  void configure(bool plate_disc, const std::array<double, 3>& external, double disc_radius);
  bool active() const { return active_; }
  // (x, y, z) in m; the plate at height plate_z (m) carrying plate_charge (C). Adds to e (V/m).
  void add(double x, double y, double z, double plate_z, double plate_charge, double& ex, double& ey,
           double& ez) const;
  void add(double x, double y, double z, const PlateCharge& plate, double& ex, double& ey, double& ez) const {
    add(x, y, z, plate.height, plate.charge, ex, ey, ez);
  }

 private:
  bool active_ = false, plate_disc_ = false;
  std::array<double, 3> external_{0, 0, 0};  // V/m
  double disc_radius_ = 0.025;               // m
  const DiscField* disc_ = nullptr;          // shared table, built on first use
};

}  // namespace tribo
