// docs/model.md §2: Hertz–Mindlin with Tsuji damping, checked law by law.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "core/bed.h"
#include "core/contact_law.h"
#include "rig_fixture.h"

namespace tribo {
namespace {

using testing::quiet_rig;
using testing::run_until;

// Head-on bead–plate impact in zero gravity: rebound speed / impact speed.
double plate_restitution(const RigConfig& c, double speed) {
  DemSystem s(c);
  s.add_bead(0, 0, c.bead_radius() + 1e-7, c.bead_radius());
  s.beads().vz[0] = -speed;
  // run through the contact, until the bead no longer touches and moves away
  run_until(s, 0.01, [&] { return s.time() > 1e-6 && s.wall_slots().contact_area[kPlate][0] == 0 && s.beads().vz[0] > 0; });
  return s.beads().vz[0] / speed;
}

// Head-on bead–bead impact in zero gravity: separation speed / approach speed.
double pair_restitution(const RigConfig& c, double speed) {
  DemSystem s(c);
  const double r = c.bead_radius();
  s.add_bead(0, 0, 0.01, r);
  s.add_bead(0, 0, 0.01 + 2 * r + 1e-7, r);
  s.beads().vz[0] = speed / 2;
  s.beads().vz[1] = -speed / 2;
  run_until(s, 0.01, [&] { return s.time() > 1e-6 && s.neighbours().slots.contact_area[0] == 0 && s.beads().vz[0] < 0; });
  return (s.beads().vz[1] - s.beads().vz[0]) / speed;
}

class RestitutionTest : public ::testing::TestWithParam<double> {};

TEST_P(RestitutionTest, BeadPlateReboundsWithConfiguredRestitution) {
  RigConfig c = quiet_rig();
  c.gravity = 0;
  const double speed = GetParam();
  const double e = plate_restitution(c, speed);
  EXPECT_NEAR(e, c.bead_box.restitution, 0.02 * c.bead_box.restitution) << "impact at " << speed << " m/s";
}

TEST_P(RestitutionTest, BeadBeadReboundsWithConfiguredRestitution) {
  RigConfig c = quiet_rig();
  c.gravity = 0;
  const double speed = GetParam();
  const double e = pair_restitution(c, speed);
  EXPECT_NEAR(e, c.bead_bead.restitution, 0.02 * c.bead_bead.restitution) << "impact at " << speed << " m/s";
}

INSTANTIATE_TEST_SUITE_P(ImpactSpeeds, RestitutionTest, ::testing::Values(0.05, 0.1, 0.3, 0.7, 1.0, 1.5, 2.0));

TEST(RestitutionTest, OtherRestitutionsAreReproducedToo) {
  // the damping comes from solving the impact, so any e in (0, 1) must come back (at a step fine
  // enough that discretisation does not blur strong damping)
  for (double e : {0.3, 0.5, 0.75, 0.95}) {
    RigConfig c = quiet_rig();
    c.gravity = 0;
    c.time_step = 5e-8;
    c.bead_box.restitution = e;
    c.bead_bead.restitution = e;
    EXPECT_NEAR(plate_restitution(c, 0.5), e, 0.02 * e) << "bead-plate, e = " << e;
    EXPECT_NEAR(pair_restitution(c, 0.5), e, 0.02 * e) << "bead-bead, e = " << e;
  }
}

// The speed at which the glass–glass contact lasts `steps` steps of c.time_step (duration falls as v^-1/5).
double speed_for_contact_steps(const RigConfig& c, double steps) {
  RigConfig probe = c;
  double lo = 1e-3, hi = 100;
  for (int k = 0; k < 100; ++k) {
    probe.max_impact_speed = std::sqrt(lo * hi);
    (shortest_contact_duration(probe) / c.time_step > steps ? lo : hi) = probe.max_impact_speed;
  }
  return probe.max_impact_speed;
}

TEST(ContactDurationTest, RestitutionHoldsAtTheWarningResolution) {
  // validate() warns only below kMinContactSteps steps per contact: a glass–glass impact resolved in
  // that many steps, at the default step, must still rebound within 2% of e (as must the softer plate)
  RigConfig c = quiet_rig();
  c.gravity = 0;
  const double speed = speed_for_contact_steps(c, kMinContactSteps);
  EXPECT_GT(speed, 1.0) << "the default step should resolve every expected impact speed";
  EXPECT_NEAR(pair_restitution(c, speed), c.bead_bead.restitution, 0.02 * c.bead_bead.restitution)
      << "bead-bead at " << speed << " m/s";
  EXPECT_NEAR(plate_restitution(c, speed), c.bead_box.restitution, 0.02 * c.bead_box.restitution)
      << "bead-plate at " << speed << " m/s";
}

TEST(ContactDurationTest, HertzImpactLastsTheClassicalDuration) {
  // undamped Hertz: t_c = 2.87 (m_eff² / (R_eff E_eff² v))^(1/5)
  RigConfig c = quiet_rig();
  c.gravity = 0;
  c.bead_box.restitution = 1.0;
  c.time_step = 1e-8;
  const double speed = 0.5;
  DemSystem s(c);
  s.add_bead(0, 0, c.bead_radius() + 1e-9, c.bead_radius());
  s.beads().vz[0] = -speed;
  double start = -1;
  run_until(s, 0.01, [&] {
    const bool touching = s.wall_slots().contact_area[kPlate][0] > 0;
    if (touching && start < 0) start = s.time();
    return start >= 0 && !touching;
  });
  const double expected = hertz_contact_duration(s.bead_wall(), c.bead_radius(), c.bead_mass(), speed);
  EXPECT_NEAR(s.time() - start, expected, 0.01 * expected);
}

TEST(ContactDurationTest, SideWallImpactLastsTheDurationOfItsEffectiveRadius) {
  // the side wall is flat in its contact law (R_eff = R, docs/model.md §1) unless given a curvature, as the
  // cross-check's probe of LAMMPS's curved zcylinder does: then R_eff = R R_w / (R + R_w). A 4 mm
  // concave radius makes R_eff 4/3 R, and the impact 5.6% shorter: well resolved at 1%.
  for (double wall_radius : {0.0, -0.004}) {
    RigConfig c = quiet_rig();
    c.gravity = 0;
    c.bead_box.restitution = 1.0;
    c.time_step = 1e-8;
    c.side_wall_contact_radius = wall_radius;
    const double speed = 0.5, r = c.bead_radius();
    DemSystem s(c);
    s.add_bead(c.box_radius - r - 1e-9, 0, 0.01, r);
    s.beads().vx[0] = speed;
    double start = -1;
    run_until(s, 0.01, [&] {
      const bool touching = s.wall_slots().contact_area[kSideWall][0] > 0;
      if (touching && start < 0) start = s.time();
      return start >= 0 && !touching;
    });
    const double radius_eff = wall_radius == 0 ? r : r * wall_radius / (r + wall_radius);
    const double expected = hertz_contact_duration(s.bead_wall(), radius_eff, c.bead_mass(), speed);
    EXPECT_NEAR(s.time() - start, expected, 0.01 * expected) << "side wall radius " << wall_radius << " m";
  }
}

TEST(TangentialForceTest, NeverExceedsCoulombLimit) {
  // random loading histories: |F_t| ≤ μ F_n after every call, and slip holds it at the limit
  Material glass{4.62e10, 0.24, 2500, 4.4};
  ContactConstants cc = make_contact_constants(glass, glass, {0.17, 0.91});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int slipping = 0;
  for (int history = 0; history < 200; ++history) {
    double xi_x = 0, xi_y = 0, xi_z = 0;
    double overlap = 1e-7;
    for (int step = 0; step < 500; ++step) {
      overlap = std::max(1e-9, overlap + 2e-8 * u(rng));
      double nx = u(rng) * 0.05, ny = u(rng) * 0.05, nz = 1;
      const double norm = std::sqrt(nx * nx + ny * ny + nz * nz);
      nx /= norm; ny /= norm; nz /= norm;
      const ContactForce f = hertz_mindlin(overlap, nx, ny, nz, 0.5 * u(rng), 0.5 * u(rng), 0.05 * u(rng),
                                           5e-4, 5.2e-6, cc, 1e-6, xi_x, xi_y, xi_z);
      const double ft = std::sqrt(f.tangential_x * f.tangential_x + f.tangential_y * f.tangential_y + f.tangential_z * f.tangential_z);
      ASSERT_LE(ft, cc.friction * f.normal_force * (1 + 1e-12) + 1e-300)
          << "history " << history << " step " << step;
      ASSERT_GE(f.normal_force, 0.0) << "F_n must not attract";
      if (ft > 0.999 * cc.friction * f.normal_force && f.normal_force > 0) ++slipping;
    }
  }
  EXPECT_GT(slipping, 0) << "the histories never reached Coulomb slip: the test would not see a broken cap";
}

TEST(ContactBatchTest, GivesTheScalarLawsForcesAndSprings) {
  // the wall loop solves its contacts as one ContactBatch: the same histories as above, 13 contacts at a
  // time (not a multiple of the SIMD width), loading and unloading, sticking and slipping, and contacts
  // without a spring yet; every force and spring as the scalar law gives it (to rounding: FMAs may
  // contract differently in the lanes)
  Material glass{4.62e10, 0.24, 2500, 4.4};
  ContactConstants cc = make_contact_constants(glass, glass, {0.17, 0.91});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  constexpr int kContacts = 13;
  ContactBatch batch;
  batch.reserve(kContacts);
  double scalar_xi[kContacts][3] = {}, batch_xi[kContacts][3] = {}, overlap[kContacts];
  for (double& d : overlap) d = 1e-7;
  int slipping = 0, sticking = 0;
  auto near = [](double a, double b, double scale) { return std::abs(a - b) <= 1e-12 * scale; };
  for (int step = 0; step < 2000; ++step) {
    ContactForce expected[kContacts];
    for (int k = 0; k < kContacts; ++k) {
      overlap[k] = std::max(1e-9, overlap[k] + 2e-8 * u(rng));
      Contact c;
      c.overlap = overlap[k];
      double nx = u(rng) * 0.05, ny = u(rng) * 0.05, nz = 1;
      const double norm = std::sqrt(nx * nx + ny * ny + nz * nz);
      c.nx = nx / norm; c.ny = ny / norm; c.nz = nz / norm;
      const double slide = k % 2 ? 0.5 : 0.005;  // half of them slip, half mostly stick
      c.rvx = slide * u(rng); c.rvy = slide * u(rng); c.rvz = 0.05 * u(rng);
      c.radius_eff = 5e-4; c.mass_eff = 5.2e-6;
      if (step % 97 == k) scalar_xi[k][0] = scalar_xi[k][1] = scalar_xi[k][2] = 0;  // a new episode
      if (step % 97 == k) batch_xi[k][0] = batch_xi[k][1] = batch_xi[k][2] = 0;
      batch.set(k, c, batch_xi[k][0], batch_xi[k][1], batch_xi[k][2]);
      expected[k] = hertz_mindlin(c, cc, 1e-6, scalar_xi[k][0], scalar_xi[k][1], scalar_xi[k][2]);
      const double ft = std::hypot(expected[k].tangential_x, expected[k].tangential_y, expected[k].tangential_z);
      (ft > 0.999 * cc.friction * expected[k].normal_force ? slipping : sticking) += 1;
    }
    batch.size = kContacts;
    batch.solve(cc, 1e-6);
    for (int k = 0; k < kContacts; ++k) {
      const ContactForce f = batch.force(k), &e = expected[k];
      const double force = std::hypot(e.fx, e.fy, e.fz) + 1e-300;
      ASSERT_TRUE(near(f.fx, e.fx, force) && near(f.fy, e.fy, force) && near(f.fz, e.fz, force) &&
                  near(f.tangential_x, e.tangential_x, force) && near(f.tangential_y, e.tangential_y, force) &&
                  near(f.tangential_z, e.tangential_z, force) && near(f.normal_force, e.normal_force, force))
          << "step " << step << " contact " << k << ": force (" << f.fx << ", " << f.fy << ", " << f.fz
          << ") against the scalar law's (" << e.fx << ", " << e.fy << ", " << e.fz << ")";
      const double spring = std::hypot(scalar_xi[k][0], scalar_xi[k][1], scalar_xi[k][2]) + 1e-300;
      const double got[3] = {batch.xi_x[k], batch.xi_y[k], batch.xi_z[k]};
      for (int a = 0; a < 3; ++a) {
        ASSERT_TRUE(near(got[a], scalar_xi[k][a], spring)) << "step " << step << " contact " << k << " spring axis " << a;
        batch_xi[k][a] = scalar_xi[k][a] = got[a];  // both go on from the same spring
      }
    }
  }
  EXPECT_GT(slipping, 1000) << "the histories should slip";
  EXPECT_GT(sticking, 1000) << "the histories should stick";
}

TEST(ContactBatchTest, AContactsForceDoesNotDependOnItsPlaceInTheBatch) {
  // which other beads touch a wall at a step decides where a contact sits in the wall batch (and which
  // stepper runs it): its force and spring must come out the same to the last bit wherever it sits, in
  // batches of 1 to 19 (the loop's remainder, unpadded, fused products differently: ~1% of them differed)
  Material glass{4.62e10, 0.24, 2500, 4.4};
  ContactConstants cc = make_contact_constants(glass, glass, {0.17, 0.91});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  auto random_contact = [&] {
    Contact c;
    c.overlap = 1e-7 * (1.5 + u(rng));
    double nx = u(rng), ny = u(rng), nz = u(rng);
    const double norm = std::sqrt(nx * nx + ny * ny + nz * nz);
    c.nx = nx / norm; c.ny = ny / norm; c.nz = nz / norm;
    c.rvx = 0.3 * u(rng); c.rvy = 0.3 * u(rng); c.rvz = 0.3 * u(rng);
    c.radius_eff = 1e-3; c.mass_eff = 1.05e-5;
    return c;
  };
  auto same_bits = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  ContactBatch alone, batch;
  alone.reserve(1);
  batch.reserve(32);
  int compared = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int size = 1 + trial % 19, place = static_cast<int>(rng() % size);
    const double spring[3] = {2e-8 * u(rng), 2e-8 * u(rng), 2e-8 * u(rng)};
    for (int k = 0; k < size; ++k) batch.set(k, random_contact(), 2e-8 * u(rng), 2e-8 * u(rng), 2e-8 * u(rng));
    const Contact c = random_contact();
    batch.set(place, c, spring[0], spring[1], spring[2]);
    batch.size = size;
    alone.set(0, c, spring[0], spring[1], spring[2]);
    alone.size = 1;
    batch.solve(cc, 1e-6);
    alone.solve(cc, 1e-6);
    const ContactForce f = batch.force(place), e = alone.force(0);
    ASSERT_TRUE(same_bits(f.fx, e.fx) && same_bits(f.fy, e.fy) && same_bits(f.fz, e.fz) &&
                same_bits(f.tangential_x, e.tangential_x) && same_bits(f.tangential_y, e.tangential_y) &&
                same_bits(f.tangential_z, e.tangential_z) && same_bits(f.normal_force, e.normal_force) &&
                same_bits(batch.xi_x[place], alone.xi_x[0]) && same_bits(batch.xi_y[place], alone.xi_y[0]) &&
                same_bits(batch.xi_z[place], alone.xi_z[0]))
        << "contact " << place << " of " << size << ": force (" << f.fx << ", " << f.fy << ", " << f.fz
        << ") alone (" << e.fx << ", " << e.fy << ", " << e.fz << ")";
    ++compared;
  }
  EXPECT_EQ(compared, 3000);
}

TEST(FrictionTest, SlidingBeadDeceleratesAtMuGThenRollsAtFiveSeventhsSpeed) {
  RigConfig c = quiet_rig();
  c.time_step = 2e-7;  // a resting contact with the soft plate: resolve it well
  const double r = c.bead_radius();
  DemSystem s(c);
  s.add_bead(0, 0, r, r);
  // let it come to rest on the plate first
  run_until(s, 0.02, [] { return false; });
  const double v0 = 0.2;
  s.beads().x[0] = -0.02;
  s.beads().vx[0] = v0;
  const double mu_g = c.bead_box.friction * c.gravity;
  const double slip_time = 2 * v0 / (7 * mu_g);  // until v = (5/7) v0
  // deceleration over the first half of the slip
  const double t0 = s.time();
  run_until(s, 0.5 * slip_time, [] { return false; });
  const double decel = (v0 - s.beads().vx[0]) / (s.time() - t0);
  EXPECT_NEAR(decel, mu_g, 0.02 * mu_g);
  // rolling without slipping afterwards
  run_until(s, slip_time, [] { return false; });
  EXPECT_NEAR(s.beads().vx[0], 5.0 / 7.0 * v0, 0.02 * 5.0 / 7.0 * v0);
  EXPECT_NEAR(s.beads().vx[0], s.beads().wy[0] * r, 0.02 * s.beads().vx[0]) << "v = ω R when rolling";
}

TEST(TorqueTest, APairContactTurnsEachBeadAboutItsCentreFromTheContactPoint) {
  // the torque on each bead of a pair is the moment of its contact force about its centre, applied at the
  // contact point x_i + (R_i − δ/2) n̂ (LAMMPS's pair granular): T_i = (R_i − δ/2) n̂ × F_i, at every
  // step of an oblique, spinning impact of unequal beads (zero gravity, no walls near)
  RigConfig c = quiet_rig();
  c.gravity = 0;
  DemSystem s(c);
  const double ri = 1e-3, rj = 0.7e-3, gap = 1e-7;
  s.add_bead(0, 0, 0.01, ri);
  s.add_bead((ri + rj + gap) * 0.5, 0, 0.01 + (ri + rj + gap) * std::sqrt(0.75), rj);
  s.beads().vz[0] = 0.2;
  s.beads().vx[1] = 0.1;
  s.beads().vz[1] = -0.2;
  s.beads().wy[0] = 150;
  int checked = 0;
  double worst = 0, largest = 0;  // N m
  for (int k = 0; k < 200; ++k) {
    s.step();
    const Beads& b = s.beads();
    const double dx = b.x[1] - b.x[0], dy = b.y[1] - b.y[0], dz = b.z[1] - b.z[0];
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz), overlap = b.radius[0] + b.radius[1] - d;
    if (overlap <= 0) continue;
    const double n[3] = {dx / d, dy / d, dz / d};
    for (int i = 0; i < 2; ++i) {
      const double arm = b.radius[i] - overlap / 2, sign = i == 0 ? 1 : -1;  // n̂ points from 0 toward 1
      const double f[3] = {b.fx[i], b.fy[i], b.fz[i]}, t[3] = {b.tx[i], b.ty[i], b.tz[i]};
      for (int a = 0; a < 3; ++a) {
        const int p = (a + 1) % 3, q = (a + 2) % 3;
        const double expected = sign * arm * (n[p] * f[q] - n[q] * f[p]);
        worst = std::max(worst, std::fabs(t[a] - expected));
        largest = std::max(largest, std::fabs(expected));
      }
    }
    ++checked;
  }
  ASSERT_GT(checked, 5) << "steps in contact";
  ASSERT_GT(largest, 0.0) << "a tangential force (else the test shows nothing)";
  EXPECT_LE(worst, 1e-9 * largest) << "N m: the torques against the moments from the contact point";
}

TEST(DropTest, BeadReboundsToRestitutionSquaredTimesHeight) {
  RigConfig c = quiet_rig();
  const double r = c.bead_radius(), h = 0.01;
  DemSystem s(c);
  s.add_bead(0, 0, r + h, r);
  // fall, bounce, and find the apex of the first rebound
  bool bounced = false;
  double apex = 0;
  run_until(s, 1.0, [&] {
    if (s.wall_slots().contact_area[kPlate][0] > 0) bounced = true;
    if (bounced && s.beads().vz[0] > 0) apex = std::max(apex, s.beads().z[0] - r);
    return bounced && s.beads().vz[0] < 0 && s.wall_slots().contact_area[kPlate][0] == 0;
  });
  const double e = c.bead_box.restitution;
  EXPECT_NEAR(apex, e * e * h, 0.02 * e * e * h);
}

}  // namespace
}  // namespace tribo
