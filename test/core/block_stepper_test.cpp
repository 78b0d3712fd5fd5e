// The block stepper (integration.stepper: block, core/block_stepper.cpp): a bead in flight follows the
// closed form; a collision that starts from the same state ends as on the fixed path; the run is
// deterministic, resumes bit for bit from a checkpoint at the end of an interval, and keeps its guards.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <utility>
#include <vector>

#include "core/step_guard.h"
#include "rig_fixture.h"

namespace tribo {
namespace {

RigConfig with_stepper(RigConfig c, RigConfig::Stepper stepper) {
  c.stepper = stepper;
  return c;
}

// the block stepper's active list alone, never a dense plan (which steps the whole bed as the fixed path
// does): a collision of two beads is all of its bed
RigConfig listed(RigConfig c) {
  c.block_dense_share = 0;
  return c;
}

TEST(BlockStepperTest, ABeadInFlightLandsOnTheClosedForm) {
  // one charged bead thrown up under gravity and a uniform field: x0 + v0 t + a t²/2 with a = g + qE/m,
  // to 1e-12 m, on the block path (which flies it in closed form) and on the fixed one (velocity Verlet
  // is exact for a constant acceleration, up to the rounding of its million sums)
  RigConfig c = testing::quiet_rig();
  c.charging.enabled = true;
  c.charging.external_field = {2e5, 0, -1e5};  // V/m
  const double q = 3e-11, x0 = -0.01, z0 = 0.02, vx0 = 0.2, vy0 = -0.05, vz0 = 0.4;  // C, m, m/s
  for (auto stepper : {RigConfig::Stepper::block, RigConfig::Stepper::fixed}) {
    DemSystem s(with_stepper(c, stepper));
    s.add_bead(x0, 0, z0, c.bead_radius());
    Beads& b = s.beads();
    b.vx[0] = vx0; b.vy[0] = vy0; b.vz[0] = vz0;
    b.charge[0] = q;
    const double ax = q * 2e5 / b.mass[0], az = -c.gravity + q * -1e5 / b.mass[0];
    for (int k = 0; k < 7; ++k) {
      s.run(10000);
      const double t = s.time();
      const Beads& now = static_cast<const DemSystem&>(s).beads();
      EXPECT_NEAR(now.x[0], x0 + vx0 * t + 0.5 * ax * t * t, 1e-12) << "t = " << t;
      EXPECT_NEAR(now.y[0], vy0 * t, 1e-12);
      EXPECT_NEAR(now.z[0], z0 + vz0 * t + 0.5 * az * t * t, 1e-12) << "t = " << t;
      EXPECT_NEAR(now.vz[0], vz0 + az * t, 1e-12);
    }
    if (stepper == RigConfig::Stepper::block) {  // it flew: no bead-step on the fine level
      EXPECT_EQ(s.flight_plan().active_bead_steps, 0u);
      EXPECT_GT(s.flight_plan().plans, 1000u);
    }
  }
}

TEST(BlockStepperTest, TheTouchingShareCountsTheBeadsInAContact) {
  // a bead resting on the still plate (in contact at every plan's start) and one in flight far above
  // it: every bead-step of the first is active and touching, none of the second
  const RigConfig c = listed(with_stepper(testing::quiet_rig(), RigConfig::Stepper::block));
  DemSystem s(c);
  const double r = c.bead_radius();
  s.add_bead(0, 0, r, r);
  s.add_bead(0.01, 0, 0.03, r);
  s.beads().vz[1] = 0.5;  // m/s, up: 0.14 s aloft
  s.run(1000);  // (the resting bead settles into its contact)
  const FlightPlan before = s.flight_plan();
  s.run(20000);
  const FlightPlan& after = s.flight_plan();
  const std::uint64_t bead_steps = after.bead_steps - before.bead_steps;
  EXPECT_EQ(bead_steps, 2u * 20000u);
  EXPECT_EQ(after.active_bead_steps - before.active_bead_steps, 20000u);
  EXPECT_EQ(after.touching_bead_steps - before.touching_bead_steps, 20000u);
}

// Two beads that collide (oblique, spinning). From the same state 5 µm before contact, both paths step
// them through the same kernel: the same velocities, spins and springs, bit for bit, without charge; with
// charge, the charge moved to 1e-3 of it: the field the exchange reads (docs/model.md §5) holds the
// partner's charge where the field last refreshed it, and the block path refreshes on its grid of 64 steps
// while the fixed one does every 30 steps and whenever the beads leave its extrapolation (measured: 5e-4). From 8 radii apart the flights end 5e-16 m apart (the fixed path's sum of
// 10⁴ drifts rounds; the closed form does not), and a contact resolved in steps of 1 µs moves its outcome
// by ~4e4/s times that: the outcomes agree to 1e-9 of the speed.
struct PairOutcome {
  Beads beads;
  double spring = 0;  // m, |ξ| of the pair's slot in mid-contact
  std::uint64_t contacts = 0;
};

PairOutcome collide(const RigConfig& c, double gap, double offset, bool charged) {
  const double r = c.bead_radius(), speed = 0.3;
  DemSystem s(c);
  const double half = std::sqrt(std::pow(2 * r + gap, 2) - offset * offset) / 2;
  s.add_bead(-half, 0, 0.01, r);
  s.add_bead(half, offset, 0.01, r);
  Beads& b = s.beads();
  b.vx[0] = speed; b.vx[1] = -speed;
  b.wz[0] = 40; b.wy[1] = -25;  // rad/s
  if (charged) {
    b.charge[0] = 2e-11;
    b.charge[1] = -1e-11;
  }
  PairOutcome out;
  const std::uint64_t flight = static_cast<std::uint64_t>(gap / (2 * speed) / c.time_step);
  s.run(flight + 5);  // mid-contact: the tangential spring is loaded
  const NeighbourList& list = s.neighbours();
  for (std::size_t k = 0; k < list.pair_count(); ++k)
    out.spring = std::hypot(list.slots.xi_x[k], list.slots.xi_y[k], list.slots.xi_z[k]);
  s.run(200);  // apart again
  out.beads = static_cast<const DemSystem&>(s).beads();
  out.contacts = s.collisions().count[kBeadBead];
  return out;
}

TEST(BlockStepperTest, ABeadBeadCollisionEndsAsOnTheFixedPath) {
  RigConfig c = testing::quiet_rig();
  c.gravity = 0;
  const double r = c.bead_radius(), speed = 0.3;
  const RigConfig fixed = with_stepper(c, RigConfig::Stepper::fixed),
                  block = listed(with_stepper(c, RigConfig::Stepper::block));
  for (double offset : {0.0, 0.3 * r, 1.1 * r}) {
    const PairOutcome a = collide(fixed, 5e-6, offset, false), b = collide(block, 5e-6, offset, false);
    ASSERT_EQ(a.contacts, 1u);
    EXPECT_EQ(b.contacts, 1u);
    EXPECT_EQ(b.beads.vx, a.beads.vx) << "offset " << offset;
    EXPECT_EQ(b.beads.vy, a.beads.vy);
    EXPECT_EQ(b.beads.wz, a.beads.wz);
    EXPECT_EQ(b.beads.wy, a.beads.wy);
    EXPECT_EQ(b.spring, a.spring);
    if (offset > 0) {
      EXPECT_GT(a.spring, 0.0);
    }
    // after a flight of 6 radii (the pre-contact states differ in their last bits)
    const PairOutcome far_a = collide(fixed, 6 * r, offset, false), far_b = collide(block, 6 * r, offset, false);
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(far_b.beads.vx[i], far_a.beads.vx[i], 1e-9 * speed) << "offset " << offset;
      EXPECT_NEAR(far_b.beads.vy[i], far_a.beads.vy[i], 1e-9 * speed);
      EXPECT_NEAR(far_b.beads.wz[i], far_a.beads.wz[i], 1e-9 * speed / r);
    }
  }
  c.charging.enabled = true;
  const PairOutcome a = collide(with_stepper(c, RigConfig::Stepper::fixed), 5e-6, 0.3 * r, true);
  const PairOutcome b = collide(listed(with_stepper(c, RigConfig::Stepper::block)), 5e-6, 0.3 * r, true);
  for (int i = 0; i < 2; ++i) {
    const double moved = a.beads.charge[i] - (i == 0 ? 2e-11 : -1e-11);
    EXPECT_NE(moved, 0.0);
    EXPECT_NEAR(b.beads.charge[i], a.beads.charge[i], 1e-3 * std::fabs(moved)) << "bead " << i;
  }
}

// A bead that meets the shaken plate at several phases, charging: from the same state 5 µm above it, the
// same rebound, spin and charge bit for bit (a lone bead's field is the same on both paths); dropped from
// 4 mm, after its flight, to 1e-9 of the impact speed (as for two beads above), on its first impact.
TEST(BlockStepperTest, APlateImpactEndsAsOnTheFixedPathAtEveryPhase) {
  RigConfig c;
  c.charging.enabled = true;
  for (double phase : {0.0, 1.3, 2.6, 3.9, 5.2}) {
    for (double height : {5e-6, 4e-3}) {
      std::array<Beads, 2> after;
      int k = 0;
      for (auto stepper : {RigConfig::Stepper::fixed, RigConfig::Stepper::block}) {
        DemSystem s(listed(with_stepper(c, stepper)));
        ShakerDrive d = c.drive;
        d.t0 = 0;
        d.phase = phase;
        ShakerMotion m;
        m.apply(d);
        s.set_shaker(m);
        s.add_bead(0, 0, m.at(0).displacement + c.bead_radius() + height, c.bead_radius());
        s.beads().vx[0] = 0.05;  // a glancing impact: friction and spin too
        s.beads().vz[0] = -0.3;
        // until the first impact is over (its counter counts it when it ends), then a little more
        testing::run_until(s, 0.1, [&] { return s.collisions().count[kBeadPlate] > 0; });
        s.run(50);
        after[k++] = static_cast<const DemSystem&>(s).beads();
      }
      const std::string where = "phase " + std::to_string(phase) + ", from " + std::to_string(height) + " m";
      if (height < 1e-5) {
        EXPECT_EQ(after[1].vz[0], after[0].vz[0]) << where;
        EXPECT_EQ(after[1].wy[0], after[0].wy[0]) << where;
        EXPECT_EQ(after[1].charge[0], after[0].charge[0]) << where;
      } else {
        EXPECT_NEAR(after[1].vz[0], after[0].vz[0], 1e-9 * 0.3) << where;
        EXPECT_NEAR(after[1].wy[0], after[0].wy[0], 1e-9 * 0.3 / c.bead_radius()) << where;
        EXPECT_NEAR(after[1].charge[0], after[0].charge[0], 1e-9 * std::fabs(after[0].charge[0])) << where;
      }
      EXPECT_NE(after[0].charge[0], 0.0) << where;
    }
  }
}

// The two steppers from one settled bed as the shaking starts, until the plate throws the beads up and the
// first plan with flights begins; `dense_steps` counts the steps before it, all in dense plans.
struct DenseStart {
  Beads start, fixed, block;
  std::uint64_t dense_steps = 0, dense_plans = 0;
};
DenseStart dense_start(const RigConfig& c) {
  DemSystem settled(c);
  build_settled_bed(settled, c);
  DemSystem fixed(with_stepper(c, RigConfig::Stepper::fixed)), block(with_stepper(c, RigConfig::Stepper::block));
  testing::restore_each(settled, {&fixed, &block});
  DenseStart out;
  out.start = static_cast<const DemSystem&>(settled).beads();
  for (int k = 0; k < 20000; ++k) {
    fixed.step();
    block.step();
    const FlightPlan& plan = block.flight_plan();
    if (plan.dense_plans != plan.plans) break;  // (this step began the first plan with flights)
    out.fixed = static_cast<const DemSystem&>(fixed).beads();
    out.block = static_cast<const DemSystem&>(block).beads();
    out.dense_steps = block.step_count() - settled.step_count();
    out.dense_plans = plan.dense_plans;
  }
  return out;
}

TEST(BlockStepperTest, ADenseBedStepsAsTheFixedPath) {
  // a settled bed as the shaking starts: every bead rests on the plate, so the plans are dense
  // (integration.block_dense_share) and step the whole bed as the fixed stepper does, bit for bit
  const DenseStart mechanics = dense_start(testing::bed_rig(1e-3, 0.3, false));
  ASSERT_GT(mechanics.dense_steps, 200u);
  ASSERT_LT(mechanics.dense_steps, 20000u) << "the flights never began";
  EXPECT_GT(mechanics.dense_plans, 5u);
  const Beads& b = mechanics.block;
  const Beads& f = mechanics.fixed;
  for (auto field : {&Beads::x, &Beads::y, &Beads::z, &Beads::vx, &Beads::vy, &Beads::vz, &Beads::wx, &Beads::wy,
                     &Beads::wz, &Beads::fx, &Beads::fy, &Beads::fz, &Beads::tx, &Beads::ty, &Beads::tz})
    EXPECT_EQ(b.*field, f.*field);
  EXPECT_NE(b.z, mechanics.start.z);  // (they moved with the plate meanwhile)
  // charging: the same positions and charges to the bit (the block stepper sums the restored bed's field one
  // step earlier, for its plan, so the extrapolation's history differs: the beads' slight sideways
  // velocities, ~1e-7 m/s, differ in their last digits)
  const DenseStart charging = dense_start(testing::bed_rig(1e-3, 0.3, true));
  ASSERT_GT(charging.dense_steps, 200u);
  EXPECT_EQ(charging.block.x, charging.fixed.x);
  EXPECT_EQ(charging.block.charge, charging.fixed.charge);
  EXPECT_NE(charging.block.charge, charging.start.charge);  // (charge moved at the contacts meanwhile)
}

TEST(BlockStepperTest, AVibratedBedIsDeterministicAndResumesBitForBit) {
  // mechanics: the same bed twice gives the same run; a checkpoint at the end of an interval (every
  // multiple of block_steps is one) restored into a new system continues exactly as the uninterrupted run
  const RigConfig c = with_stepper(testing::bed_rig(1e-3), RigConfig::Stepper::block);
  DemSystem a(c), b(c);
  build_settled_bed(a, c);
  build_settled_bed(b, c);
  while (a.step_count() % static_cast<std::uint64_t>(c.block_steps) != 0 || a.step_count() < 150000) a.step();
  std::stringstream checkpoint;
  a.save(checkpoint);
  a.run(40000);
  b.run(a.step_count() - b.step_count());
  DemSystem restored(c);
  restored.restore(checkpoint);
  restored.run(40000);
  for (const DemSystem* other : {&b, &restored}) {
    EXPECT_EQ(other->time(), a.time());
    EXPECT_EQ(other->beads().x, a.beads().x);
    EXPECT_EQ(other->beads().vz, a.beads().vz);
    EXPECT_EQ(other->beads().wx, a.beads().wx);
    EXPECT_EQ(other->collisions().count[kBeadBead], a.collisions().count[kBeadBead]);
  }
  EXPECT_GT(a.collisions().count[kBeadPlate], 0u);
  // most bead-steps are flights
  EXPECT_LT(a.flight_plan().active_bead_steps, a.flight_plan().bead_steps / 2);
}

TEST(BlockStepperTest, ARestoredBedStartsCharging) {
  // a settled bed saved without charging, restored into a charging block-stepped system (as tribo_bench
  // does with its settled beds): its field is made at the first step
  const RigConfig plain = testing::bed_rig(1e-3);
  DemSystem settled(plain);
  build_settled_bed(settled, plain);
  std::stringstream checkpoint;
  settled.save(checkpoint);
  DemSystem s(with_stepper(testing::bed_rig(1e-3, 0.3, true), RigConfig::Stepper::block));
  s.restore(checkpoint);
  s.run(100000);
  EXPECT_GT(s.bead_charge(), 0.0);
  EXPECT_EQ(s.field().ex.size(), s.beads().size());
}

TEST(BlockStepperTest, OneFieldThreadAndTwoGiveTheSameRun) {
  // the 8 g bed, its field's sums split over the two threads (by default its 764 beads sum on one)
  // (settled once: both start from its checkpoint)
  RigConfig c = with_stepper(testing::bed_rig(8e-3, 0.3, true), RigConfig::Stepper::block);
  c.charging.field.thread_beads = 256;
  DemSystem settled(c);
  build_settled_bed(settled, c);
  c.charging.field.threads = 1;
  DemSystem one(c);
  c.charging.field.threads = 2;
  DemSystem two(c);
  testing::restore_each(settled, {&one, &two});
  ASSERT_GE(one.beads().size(), std::size_t(c.charging.field.thread_beads));
  ASSERT_EQ(one.beads().x, two.beads().x);
  one.run(30000);
  two.run(30000);
  EXPECT_EQ(one.beads().x, two.beads().x);
  EXPECT_EQ(one.beads().charge, two.beads().charge);
  EXPECT_GT(std::fabs(one.bead_charge()), 0.0);
}

TEST(BlockStepperTest, MaskedPlansStepAsTheActiveList) {
  // integration.block_masked_share: a plan's kicks, drifts and forces over every bead with the flying ones
  // masked give the run of the active list's loops, bit for bit, flying beads' held forces included (the
  // charged 1 g bed shaken from settled, every other bead lifted by 1 mm so that the field has a vertical
  // part at the beads (in one layer it has none); a share of 1e-9 masks every plan with flights and an
  // active bead, 0 none), looked at every 151 steps, often within a masked plan
  RigConfig c = with_stepper(testing::bed_rig(1e-3, 0.3, true), RigConfig::Stepper::block);
  DemSystem settled(c);
  build_settled_bed(settled, c);
  Beads& lifted = settled.beads();
  for (std::size_t i = 1; i < lifted.size(); i += 2) lifted.z[i] += 1e-3;
  c.block_masked_share = 0;
  DemSystem listed_loops(c);
  c.block_masked_share = 1e-9;
  DemSystem masked_loops(c);
  testing::restore_each(settled, {&listed_loops, &masked_loops});
  int within_masked = 0;
  for (int look = 0; look < 200; ++look) {
    listed_loops.run(151);
    masked_loops.run(151);
    const FlightPlan& plan = masked_loops.flight_plan();
    within_masked += plan.valid && plan.masked;
    const Beads& a = static_cast<const DemSystem&>(listed_loops).beads();
    const Beads& b = static_cast<const DemSystem&>(masked_loops).beads();
    for (auto field : {&Beads::x, &Beads::y, &Beads::z, &Beads::vx, &Beads::vy, &Beads::vz, &Beads::wx, &Beads::wy,
                       &Beads::wz, &Beads::fx, &Beads::fy, &Beads::fz, &Beads::tx, &Beads::ty, &Beads::tz,
                       &Beads::charge})
      ASSERT_EQ(b.*field, a.*field) << "at step " << masked_loops.step_count();
  }
  EXPECT_GT(within_masked, 5);
  EXPECT_EQ(listed_loops.flight_plan().masked_plans, 0u);
  EXPECT_GT(masked_loops.flight_plan().masked_plans, 100u);
  EXPECT_LT(masked_loops.flight_plan().active_bead_steps, masked_loops.flight_plan().bead_steps / 2);
  EXPECT_NE(static_cast<const DemSystem&>(masked_loops).beads().z, static_cast<const DemSystem&>(settled).beads().z);
}

// The law of AFlyingBeadTakesEachMovedChargeFromItsStepOn over 5 ms of the 8 g bed, after its first 0.05 s
// (the 1 g bed lands all at once, in dense plans, which have no flights), with at most `rebase_beads`
// beads re-based at a time
struct FlightLawCheck {
  int checked = 0, with_moved_charge = 0;
  double worst = 0, largest_jump = 0;  // m/s; m/s, the largest (q/m) δ dt of a change at a flying bead
  // V/m: the largest difference between a flying bead's field and the field solver's extrapolation at it
  // (the one the fixed path steps with), and the largest |E| of a flying bead
  double worst_field = 0, largest_field = 0;
  double worst_position = 0;  // m: a flying bead's move over a step against its closed form over that step
  std::uint64_t rebases_in_plans = 0, restarts = 0;
};

FlightLawCheck check_flight_law(int rebase_beads) {
  RigConfig c = with_stepper(testing::bed_rig(8e-3, 0.3, true), RigConfig::Stepper::block);
  c.charging.field.rebase_beads = rebase_beads;
  DemSystem s(c);
  build_settled_bed(s, c);
  s.run(50000);
  const double dt = s.time_step();
  const DemSystem& view = s;
  std::vector<double> ex, ey, ez, ex1, ey1, ez1;
  FlightLawCheck r;
  const std::uint64_t restarts_before = s.flight_plan().flight_restarts;
  for (int step = 0; step < 5000; ++step) {
    const FlightPlan& plan = s.flight_plan();
    const bool in_plan = plan.valid && !plan.dense;
    const std::uint64_t plans = plan.plans, restarts = plan.flight_restarts, since = plan.flights_start;
    const std::uint64_t plan_rebases = plan.field_rebases;
    const std::vector<double> vx = view.beads().vx, vy = view.beads().vy, vz = view.beads().vz;
    const std::vector<double> x = view.beads().x, y = view.beads().y, z = view.beads().z;
    s.stepping_field(ex, ey, ez);
    std::vector<double> flying = plan.flying;
    // the flight's field's slope over this step: the field's, and the changes of slope since the flights
    // began (the third derivative of their moments' cubic, 6 c3)
    std::vector<double> sx = plan.field_slope_x, sy = plan.field_slope_y, sz = plan.field_slope_z;
    if (in_plan)
      for (std::size_t i = 0; i < sx.size(); ++i) {
        sx[i] += 6 * plan.moved_x[3][i];
        sy[i] += 6 * plan.moved_y[3][i];
        sz[i] += 6 * plan.moved_z[3][i];
      }
    s.step();
    if (!in_plan || s.flight_plan().plans != plans || s.flight_plan().flight_restarts != restarts ||
        s.flight_plan().flights_start != since || !s.flight_plan().valid)
      continue;  // the plan ended (or restarted) at this step: its field was made anew
    r.rebases_in_plans += s.flight_plan().field_rebases - plan_rebases;
    s.stepping_field(ex1, ey1, ez1);
    const FieldSolver::Linear solver = s.field().linear(s.step_count());
    const Beads& b = view.beads();
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (flying[i] == 0 || b.charge[i] == 0) continue;
      r.worst_field = std::max({r.worst_field, std::fabs(ex1[i] - (solver.base_x[i] + solver.steps * solver.slope_x[i])),
                                std::fabs(ey1[i] - (solver.base_y[i] + solver.steps * solver.slope_y[i])),
                                std::fabs(ez1[i] - (solver.base_z[i] + solver.steps * solver.slope_z[i]))});
      r.largest_field = std::max({r.largest_field, std::fabs(ex1[i]), std::fabs(ey1[i]), std::fabs(ez1[i])});
      const double k = b.charge[i] * b.inv_mass[i];
      const double jump = k * dt * std::sqrt(std::pow(ex1[i] - ex[i] - sx[i], 2) + std::pow(ey1[i] - ey[i] - sy[i], 2) +
                                              std::pow(ez1[i] - ez[i] - sz[i], 2));
      r.largest_jump = std::max(r.largest_jump, jump);
      r.with_moved_charge += jump > 1e-14;
      const double dvx = b.vx[i] - vx[i] - k * (ex[i] + 0.5 * sx[i]) * dt;
      const double dvy = b.vy[i] - vy[i] - k * (ey[i] + 0.5 * sy[i]) * dt;
      const double dvz = b.vz[i] - vz[i] - (-c.gravity + k * (ez[i] + 0.5 * sz[i])) * dt;
      r.worst = std::max(r.worst, std::sqrt(dvx * dvx + dvy * dvy + dvz * dvz));
      // x_{n+1} − x_n = v_n dt + (g + (q/m) E_n) dt²/2 + (q/m) s dt²/6
      const double dx = b.x[i] - x[i] - vx[i] * dt - k * (0.5 * ex[i] + sx[i] / 6) * dt * dt;
      const double dy = b.y[i] - y[i] - vy[i] * dt - k * (0.5 * ey[i] + sy[i] / 6) * dt * dt;
      const double dz = b.z[i] - z[i] - vz[i] * dt - (0.5 * (-c.gravity + k * ez[i]) + k * sz[i] / 6) * dt * dt;
      r.worst_position = std::max(r.worst_position, std::sqrt(dx * dx + dy * dy + dz * dz));
      ++r.checked;
    }
  }
  r.restarts = s.flight_plan().flight_restarts - restarts_before;
  return r;
}

TEST(BlockStepperTest, AFlyingBeadTakesEachMovedChargeFromItsStepOn) {
  // The charge moved at the active beads' contacts changes the field the flying beads step with at that
  // step (DemSystem::stepping_field), and their flights take it from then on, by their moments, with no
  // restart. The law, step by step within a plan: a flying bead's velocity changes over a step by
  // (g + (q/m) (E_n + s/2)) dt, E_n its field at the step's start and s its field's slope per step (the
  // trapezoid of its straight line; a charge moved at the step's end acts from there), its position by
  // v_n dt + (g + (q/m) E_n) dt²/2 + (q/m) s dt²/6; and its field is the field solver's extrapolation at it,
  // the one the fixed path steps with.
  const FlightLawCheck r = check_flight_law(0);
  ASSERT_GT(r.checked, 10000) << "flying, charged bead-steps within plans";
  // moved charges reached flying beads within their plans, each by far more than the law's rounding
  ASSERT_GT(r.with_moved_charge, 100);
  EXPECT_GT(r.largest_jump, 1e3 * 1e-15);
  EXPECT_LE(r.worst, 1e-15) << "m/s: a flying bead's velocity change over a step against the field it steps with";
  EXPECT_EQ(r.restarts, 0u) << "the moved charges restarted the flights";
  EXPECT_LE(r.worst_position, 1e-16) << "m: a flying bead's move over a step against its closed form";
  EXPECT_LE(r.worst_field, 1e-9 * r.largest_field) << "V/m: a flying bead's field against the field solver's";
  RecordProperty("flying_bead_steps_checked", std::to_string(r.checked));
  RecordProperty("with_a_moved_charge", std::to_string(r.with_moved_charge));
  RecordProperty("worst_field_difference_relative", std::to_string(r.worst_field / r.largest_field));
}

TEST(BlockStepperTest, AFlyingBeadTakesEachReBasingAndRidingChargeFromItsStepOn) {
  // The same law with re-basing on (charging.field_rebase_beads): a re-basing within a plan, and each
  // moved charge then riding its bead's line, changes the field's value and its slope from that step on,
  // which the flights take by their moments too (the cubic in n), with no restart; s is then the field's
  // slope plus its changes since the flights began.
  const FlightLawCheck r = check_flight_law(8);
  ASSERT_GT(r.checked, 10000) << "flying, charged bead-steps within plans";
  ASSERT_GT(r.with_moved_charge, 100);
  ASSERT_GT(r.rebases_in_plans, 10u) << "re-basings within plans (else the test shows nothing)";
  EXPECT_GT(r.largest_jump, 1e3 * 1e-15);
  EXPECT_LE(r.worst, 1e-15) << "m/s: a flying bead's velocity change over a step against the field it steps with";
  EXPECT_EQ(r.restarts, 0u) << "the re-basings or riding charges restarted the flights";
  EXPECT_LE(r.worst_position, 1e-16) << "m: a flying bead's move over a step against its closed form";
  EXPECT_LE(r.worst_field, 1e-9 * r.largest_field) << "V/m: a flying bead's field against the field solver's";
  RecordProperty("worst_field_difference_relative", std::to_string(r.worst_field / r.largest_field));
  RecordProperty("flying_bead_steps_checked", std::to_string(r.checked));
  RecordProperty("rebases_in_plans", std::to_string(r.rebases_in_plans));
}

// A plan under way, three steps or more into its flights (not a dense plan)
bool in_flight(const DemSystem& s) {
  const FlightPlan& p = s.flight_plan();
  return s.mid_plan() && !p.dense && s.step_count() >= p.flights_start + 3;
}

// The bed of `c`, settled and shaken 50 ms, then stepped until a plan is in flight (at most 1000
// steps more)
void shake_into_a_flight(DemSystem& s, const RigConfig& c) {
  build_settled_bed(s, c);
  s.run(50000);
  for (int tries = 0; tries < 1000 && !in_flight(s); ++tries) s.step();
}

TEST(BlockStepperTest, APlanEndedEarlyLeavesEachFlyingBeadItsForceOfNow) {
  // A plan ended before its end (the mutable view, a new drive, a change of settings) starts the next one
  // from the beads' forces and field as they stand: a flying bead's must be those of now, q E_n and
  // −m g + q E_n with E_n the field it steps with (its field at its flight's start moved on by the slope
  // and the moved charges), not those of its flight's start. The 8 g bed shaken and charging, block
  // stepper; the plan ended at its third step or later.
  RigConfig c = with_stepper(testing::bed_rig(8e-3, 0.3, true), RigConfig::Stepper::block);
  DemSystem s(c);
  shake_into_a_flight(s, c);
  ASSERT_TRUE(in_flight(s)) << "no plan three steps into its flights";
  std::vector<double> ex, ey, ez;
  s.stepping_field(ex, ey, ez);
  const std::vector<double> flying = s.flight_plan().flying;
  const std::vector<double> fx0 = static_cast<const DemSystem&>(s).beads().fx;
  const Beads& b = s.beads();  // the mutable view: the plan ends here
  ASSERT_FALSE(s.flight_plan().valid);
  int checked = 0;
  double worst = 0, stale = 0;  // N: against the force of now; the force of the flight's start against it
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (flying[i] == 0 || b.charge[i] == 0) continue;
    const double q = b.charge[i];
    worst = std::max({worst, std::fabs(b.fx[i] - q * ex[i]), std::fabs(b.fy[i] - q * ey[i]),
                      std::fabs(b.fz[i] - (-b.mass[i] * c.gravity + q * ez[i]))});
    worst = std::max({worst, std::fabs(q * (s.field().ex[i] - ex[i])), std::fabs(q * (s.field().ez[i] - ez[i]))});
    stale = std::max(stale, std::fabs(fx0[i] - q * ex[i]));
    ++checked;
  }
  ASSERT_GT(checked, 100) << "flying charged beads";
  const double weight = b.mass[0] * c.gravity;
  EXPECT_GT(stale, 1e3 * 1e-14 * weight) << "the field moved on since the flights began (else the test shows nothing)";
  EXPECT_LE(worst, 1e-14 * weight) << "N: a flying bead's force and field against those of now";
  RecordProperty("stale_force_N", std::to_string(stale));
}

TEST(BlockStepperTest, ACheckpointSavedMidPlanHoldsEachFlyingBeadsForceOfNow) {
  // a save while a plan is under way (the simulator's ~save_checkpoint, a shut-down node): the restored run
  // plans afresh from the saved forces, so a flying bead's must be those of now, as the plan's end would
  // have them, not its flight's start's. The 8 g bed shaken and charging, block stepper.
  RigConfig c = with_stepper(testing::bed_rig(8e-3, 0.3, true), RigConfig::Stepper::block);
  DemSystem s(c);
  shake_into_a_flight(s, c);
  ASSERT_TRUE(in_flight(s)) << "no plan three steps into its flights";
  std::stringstream checkpoint;
  s.save(checkpoint);
  const std::vector<double> start_fx = std::as_const(s).beads().fx;  // (its flights' start: the const view)
  DemSystem restored(c);
  restored.restore(checkpoint);
  const Beads& now = s.beads();  // the mutable view ends the plan: each flying bead's force of now
  EXPECT_EQ(restored.beads().fx, now.fx);
  EXPECT_EQ(restored.beads().fy, now.fy);
  EXPECT_EQ(restored.beads().fz, now.fz);
  EXPECT_NE(start_fx, now.fx) << "the field moved on since the flights began (else the test shows nothing)";
}

TEST(BlockStepperTest, TheGuardsFindANanInAFlyingBead) {
  const RigConfig c = with_stepper(testing::bed_rig(1e-3, 0.2, true), RigConfig::Stepper::block);
  DemSystem s(c);
  build_settled_bed(s, c);
  s.run(20000);
  GuardedStepper guarded(s, StepLimits());
  s.beads().vz[40] = std::nan("");
  std::optional<StepFault> fault;
  for (int k = 0; k < 200 && !fault; ++k) fault = guarded.step();
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->what, "non-finite state");
  EXPECT_EQ(fault->bead, 40) << fault->message();
}

}  // namespace
}  // namespace tribo
