// docs/model.md §2–3: a single bead on the vibrating plate (the bouncing ball), and a drive changed
// between the steps of a vibrated bed.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <utility>

#include "core/bed.h"
#include "core/dem.h"
#include "rig_fixture.h"

namespace tribo {
namespace {

using testing::quiet_rig;
using testing::run_until;

// A bead at rest on the plate, moved down with it to the plate's lowest point −A, where the drive of
// drive_with_gamma() starts at rest.
DemSystem resting_bead(const RigConfig& c, double amplitude) {
  DemSystem s(c);
  s.add_bead(0, 0, c.bead_radius(), c.bead_radius());
  run_until(s, 0.05, [] { return false; });  // settle onto the plate
  s.beads().z[0] -= amplitude;
  s.set_time(0);
  return s;
}

// Starts at phase −π/2, the plate at its lowest and at rest: no velocity jump that would kick the
// bead off (a start at phase 0 hits a resting bead at Aω).
ShakerDrive drive_with_gamma(const RigConfig& c, double gamma, double frequency) {
  ShakerDrive d;
  d.t0 = 0;
  d.phase = -M_PI / 2;
  d.frequency = frequency;
  const double omega = 2 * M_PI * frequency;
  d.amplitude = gamma * c.gravity / (omega * omega);
  return d;
}

TEST(VibratedPlateTest, BelowGammaOneTheBeadNeverLeavesThePlate) {
  RigConfig c = quiet_rig();
  for (double gamma : {0.5, 0.9}) {
    const ShakerDrive d = drive_with_gamma(c, gamma, 20);
    DemSystem s = resting_bead(c, d.amplitude);
    s.apply_drive(d);
    bool left = false;
    run_until(s, 0.2, [&] {  // four periods
      if (s.wall_slots().contact_area[kPlate][0] == 0) left = true;
      return left;
    });
    EXPECT_FALSE(left) << "Gamma = " << gamma << ": the bead left the plate at t = " << s.time();
  }
}

TEST(VibratedPlateTest, AboveGammaOneTheBeadTakesOffWherePlateDeceleratesFasterThanG) {
  RigConfig c = quiet_rig();
  const double frequency = 20, period = 1 / frequency;
  for (double gamma : {1.5, 2.41, 4.0}) {
    const ShakerDrive d = drive_with_gamma(c, gamma, frequency);
    DemSystem s = resting_bead(c, d.amplitude);
    s.apply_drive(d);
    ASSERT_TRUE(run_until(s, period, [&] { return s.wall_slots().contact_area[kPlate][0] == 0; }))
        << "no take-off in the first period at Gamma = " << gamma;
    // first time the plate's downward acceleration exceeds g: sin θ = 1/Γ, θ = ωt − π/2
    const double expected = (std::asin(1 / gamma) + M_PI / 2) / (2 * M_PI * frequency);
    EXPECT_NEAR(s.time(), expected, 0.01 * period) << "Gamma = " << gamma;
  }
}

TEST(VibratedPlateTest, ApexNeverExceedsTheHighestPossibleBounce) {
  RigConfig c = quiet_rig();
  const double frequency = 20, omega = 2 * M_PI * frequency;
  for (double gamma : {2.41, 4.0}) {
    const ShakerDrive d = drive_with_gamma(c, gamma, frequency);
    DemSystem s = resting_bead(c, d.amplitude);
    s.apply_drive(d);
    const double e = c.bead_box.restitution, a = d.amplitude;
    // the bead leaves at most A above the mean plate, at most (1+e)/(1-e) A ω fast
    const double bound = a + a * a * omega * omega / (2 * c.gravity) * std::pow((1 + e) / (1 - e), 2);
    double apex = 0;
    run_until(s, 2.0, [&] {
      apex = std::max(apex, s.beads().z[0] - c.bead_radius());
      return false;
    });
    EXPECT_LE(apex, bound) << "Gamma = " << gamma;
    EXPECT_GT(apex, a) << "Gamma = " << gamma << ": the bead should bounce above the plate's top";
  }
}

TEST(EnergyTest, ElasticFrictionlessBeadsKeepTheirEnergy) {
  // e = 1, μ = 0, static walls: total energy (kinetic + gravitational) between collisions
  RigConfig c = quiet_rig();
  c.bead_bead = {0.0, 1.0};
  c.bead_box = {0.0, 1.0};
  c.time_step = 1e-6;
  DemSystem s(c);
  const double r = c.bead_radius();
  const double xs[] = {-0.006, -0.002, 0.002, 0.006, 0.0};
  for (int i = 0; i < 5; ++i) {
    s.add_bead(xs[i], 0.001 * i, 0.004 + 0.003 * i, r);
    s.beads().vx[i] = (i % 2 ? -0.3 : 0.3);
    s.beads().vy[i] = 0.1 * (i - 2);
    s.beads().vz[i] = -0.2;
  }
  auto free_flight = [&] {
    for (double a : s.neighbours().slots.contact_area) if (a > 0) return false;
    for (int w = 0; w < kWallCount; ++w)
      for (double a : s.wall_slots().contact_area[w]) if (a > 0) return false;
    return true;
  };
  s.step();
  const double e0 = s.kinetic_energy() + s.potential_energy();
  double worst = 0;
  int checks = 0;
  std::uint64_t contacts = s.neighbours().builds();
  for (int k = 0; k < 100000; ++k) {
    s.step();
    if (free_flight()) {
      worst = std::max(worst, std::abs(s.kinetic_energy() + s.potential_energy() - e0) / e0);
      ++checks;
    }
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_GT(checks, 1000);
  EXPECT_GT(s.neighbours().builds(), contacts) << "the beads should have moved and collided";
}

// A step is a whole velocity-Verlet step whenever the beads are looked at (the fixed path makes its last
// half kick with the next step's first, or at a look): a bead falling freely has v = −g t after any
// number of steps, and a vibrated bed looked at after every step runs bit for bit as one never looked at.
TEST(VelocityVerletTest, EveryLookAtTheBeadsSeesTheWholeStep) {
  {
    const RigConfig c = quiet_rig();
    DemSystem s(c);
    s.add_bead(0, 0, 0.05, c.bead_radius());
    for (int steps : {1, 2, 37, 1000}) {
      DemSystem falling = s;
      falling.run(steps);
      const double t = steps * c.time_step;
      EXPECT_NEAR(std::as_const(falling).beads().vz[0], -c.gravity * t, 1e-12) << steps << " steps";
      EXPECT_NEAR(falling.kinetic_energy(), 0.5 * falling.beads().mass[0] * std::pow(c.gravity * t, 2), 1e-18)
          << steps << " steps";
    }
  }
  const RigConfig c = testing::bed_rig(8e-3, 0.3);  // (a bed of many contacts: in free flight under
  DemSystem looked(c);                               // gravity alone, other sums often round alike)
  build_settled_bed(looked, c);
  looked.run(20000);  // beads in flight, on the plate, on each other
  DemSystem blind = looked;
  double seen = 0;
  for (int k = 0; k < 5000; ++k) {
    looked.step();
    seen += std::as_const(looked).beads().vz[k % looked.beads().size()] + looked.rms_speed();
    blind.step();
  }
  EXPECT_TRUE(std::isfinite(seen));
  std::ostringstream a, b;
  looked.save(a);
  blind.save(b);
  EXPECT_EQ(a.str(), b.str()) << "a look between steps changed the run";
}

// A drive applied between steps acts from its t0 on and disturbs nothing before: the run of a
// vibrated 8 g bed, its contacts loaded, is the same bit for bit up to t0 with or without it. (Forces
// computed again at the same positions would advance every contact's tangential spring twice.)
TEST(DriveChangeTest, ADriveForLaterLeavesTheRunUntilItsStartUnchanged) {
  const RigConfig c = testing::bed_rig(8e-3, 0.3);
  DemSystem unchanged(c), changed(c);
  for (DemSystem* s : {&unchanged, &changed}) {
    build_settled_bed(*s, c);
    s->run(20000);  // 20 ms of vibration: beads in flight, on the plate, on each other
  }
  const double t0 = changed.time() + 0.005;
  changed.apply_drive(changed.shaker().continued(t0, true, 25, 1.0e-3, 0));
  int steps_before = 0;
  while (changed.time() + 0.5 * c.time_step < t0) {
    unchanged.step();
    changed.step();
    ++steps_before;
  }
  ASSERT_GT(steps_before, 4000);
  const Beads& a = unchanged.beads();
  const Beads& b = changed.beads();
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.x[i], b.x[i]) << "bead " << i;
    ASSERT_EQ(a.z[i], b.z[i]) << "bead " << i;
    ASSERT_EQ(a.vz[i], b.vz[i]) << "bead " << i;
    ASSERT_EQ(a.wx[i], b.wx[i]) << "bead " << i;
  }
  unchanged.run(2000);
  changed.run(2000);
  EXPECT_NE(unchanged.plate().displacement, changed.plate().displacement) << "the new drive acts after t0";
}

}  // namespace
}  // namespace tribo
