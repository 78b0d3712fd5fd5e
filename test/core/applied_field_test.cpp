// docs/model.md §4, optional fields: an external uniform field and the field of the plate's charge (a
// uniform disc), both acting on the beads and at contacts.
#include <gtest/gtest.h>

#include <cmath>

#include "core/applied_field.h"
#include "core/charging.h"
#include "core/dem.h"
#include "rig_fixture.h"

namespace tribo {
namespace {

using testing::quiet_rig;
using testing::run_until;

TEST(AppliedFieldTest, UniformExternalFieldExertsQE0OnABeadInFreeFlight) {
  RigConfig c = quiet_rig();
  c.charging.enabled = true;
  c.charging.external_field = {2.5e5, -1.0e5, 4.0e5};  // V/m
  DemSystem s(c);
  const double r = c.bead_radius();
  s.add_bead(0.003, -0.002, 0.01, r);  // 10 mm up: in flight, touching nothing
  const double q = 3e-11;              // C
  s.beads().charge[0] = q;
  s.step();
  s.step();
  const Beads& b = s.beads();
  ASSERT_EQ(s.wall_slots().contact_area[kPlate][0], 0.0);
  const double m = b.mass[0];
  EXPECT_NEAR(b.fx[0], q * 2.5e5, 1e-9 * std::abs(q * 2.5e5));
  EXPECT_NEAR(b.fy[0], q * -1.0e5, 1e-9 * std::abs(q * 1.0e5));
  EXPECT_NEAR(b.fz[0], q * 4.0e5 - m * c.gravity, 1e-9 * std::abs(q * 4.0e5 - m * c.gravity));
}

TEST(AppliedFieldTest, DiscFieldOnItsAxisMatchesTheClosedForm) {
  // E_z = σ/(2ε0) (1 − z/√(z² + R²)) on the axis; in units of σ/(2ε0) that is 1 − ζ/√(ζ² + 1)
  const DiscField disc;
  for (double zeta : {0.002, 0.04, 0.1, 0.37, 1.0, 2.5, 8.0, 20.0}) {
    double radial, axial;
    disc.at(0, zeta, radial, axial);
    const double exact = 1 - zeta / std::sqrt(zeta * zeta + 1);
    EXPECT_NEAR(axial, exact, 0.01 * exact) << "zeta = " << zeta;
    EXPECT_NEAR(radial, 0, 1e-12);
  }
}

TEST(AppliedFieldTest, DiscFieldOffAxisMatchesASumOfPointCharges) {
  // the table (ring integrals, interpolated) against the disc cut into 400 × 400 point charges
  const DiscField disc;
  const int cells = 400;
  const double h = 2.0 / cells;  // disc radius 1
  for (auto point : {std::array<double, 2>{0.5, 0.2}, {0.9, 0.08}, {0.3, 1.5}, {1.1, 0.3}}) {
    const double rho = point[0], zeta = point[1];
    double sum_r = 0, sum_z = 0;  // in units of σ/(2ε0): each cell σ h², k = 1/(4πε0) → h²/(2π)
    for (int a = 0; a < cells; ++a)
      for (int b = 0; b < cells; ++b) {
        const double x = -1 + (a + 0.5) * h, y = -1 + (b + 0.5) * h;
        if (x * x + y * y > 1) continue;
        const double dx = rho - x, dy = -y, dz = zeta, d2 = dx * dx + dy * dy + dz * dz;
        const double w = h * h / (2 * M_PI) / (d2 * std::sqrt(d2));
        sum_r += w * dx;
        sum_z += w * dz;
      }
    double radial, axial;
    disc.at(rho, zeta, radial, axial);
    EXPECT_NEAR(axial, sum_z, 0.01 * std::hypot(sum_r, sum_z)) << "rho " << rho << " zeta " << zeta;
    EXPECT_NEAR(radial, sum_r, 0.01 * std::hypot(sum_r, sum_z)) << "rho " << rho << " zeta " << zeta;
  }
}

TEST(AppliedFieldTest, ChargedPlateAttractsAChargedBeadAtTheDiscField) {
  // A bead bounces on the plate and charges it; in flight, the force on the bead is −mg plus q times the
  // disc field of the plate's account at the bead (a lone bead has no bead field).
  RigConfig c = quiet_rig();
  c.charging.enabled = true;
  c.charging.relaxation_fraction = 0;
  c.charging.plate_field = true;
  DemSystem s(c);
  const double r = c.bead_radius();
  s.add_bead(0.004, 0.003, r + 0.003, r);
  bool touched = false;
  ASSERT_TRUE(run_until(s, 0.1, [&] {
    const bool in = s.wall_slots().contact_area[kPlate][0] > 0;
    touched |= in;
    return touched && !in && s.beads().vz[0] > 0.05;  // rebounding, off the plate
  }));
  s.step();
  const Beads& b = s.beads();
  const double q = b.charge[0], plate = s.wall_charge()[kPlate];
  ASSERT_GT(q, 0.0);
  ASSERT_LT(plate, 0.0);
  const double radius = c.box_radius, sigma = plate / (M_PI * radius * radius);
  const DiscField disc;
  double radial, axial;
  disc.at(std::hypot(b.x[0], b.y[0]) / radius, (b.z[0] - s.plate().displacement) / radius, radial, axial);
  const double ez = sigma / (2 * kVacuumPermittivity) * axial;
  EXPECT_LT(ez, 0.0) << "a negative plate's field points down at the bead";
  const double electric_fz = b.fz[0] + b.mass[0] * c.gravity;
  EXPECT_NEAR(electric_fz, q * ez, 1e-6 * std::abs(q * ez));
}

TEST(AppliedFieldTest, ExternalFieldAtTheContactChangesTheTransfer) {
  // Δq ∝ (Δφ/e − δc E_c·n̂): a field along −n̂ (here +z: n̂ points down into the plate) adds to the
  // contact potential, one along +n̂ works against it. First contact of a falling bead, q = 0.
  auto first_contact_charge = [](double ez) {
    RigConfig c = quiet_rig();
    c.charging.enabled = true;
    c.charging.relaxation_fraction = 0;
    c.charging.tunnelling_distance = 2e-7;  // δc E below: 0.2 V at 1e6 V/m
    c.charging.external_field = {0, 0, ez};
    DemSystem s(c);
    const double r = c.bead_radius();
    s.add_bead(0, 0, r + 0.001, r);
    bool touched = false;
    run_until(s, 0.05, [&] {
      const bool in = s.wall_slots().contact_area[kPlate][0] > 0;
      touched |= in;
      return touched && !in;
    });
    return s.beads().charge[0];
  };
  const double none = first_contact_charge(0), up = first_contact_charge(1e6), down = first_contact_charge(-1e6);
  // Δφ/e = 0.5 V and δc E = 0.2 V: up gives 0.7/0.5 of the charge, down 0.3/0.5 (to the field's
  // small effect on the bounce)
  EXPECT_NEAR(up / none, 1.4, 0.02);
  EXPECT_NEAR(down / none, 0.6, 0.02);
}

}  // namespace
}  // namespace tribo
