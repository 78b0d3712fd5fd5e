// docs/model.md §4–5: charge exchange at contacts and the field of the charges.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>
#include <utility>
#include <vector>

#include "core/bed.h"
#include "core/charging.h"
#include "core/direct_sum.h"
#include "core/field.h"
#include "rig_fixture.h"

namespace tribo {
namespace {

using testing::quiet_rig;
using testing::run_until;

RigConfig charging_rig() {
  RigConfig c = quiet_rig();
  c.charging.enabled = true;
  c.charging.relaxation_fraction = 0;
  return c;
}

TEST(ChargingTest, GlassOnPolypropyleneChargesPositiveAndThePlateNegative) {
  RigConfig c = charging_rig();
  DemSystem s(c);
  s.add_bead(0, 0, c.bead_radius() + 0.002, c.bead_radius());
  run_until(s, 0.1, [] { return false; });  // falls, bounces, rests
  EXPECT_GT(s.beads().charge[0], 0.0) << "glass (4.40 eV) on PP (4.90 eV) must charge positive";
  EXPECT_LT(s.wall_charge()[kPlate], 0.0);
  EXPECT_NEAR(s.wall_charge()[kPlate], -s.beads().charge[0], 1e-12 * s.beads().charge[0]);
}

TEST(ChargingTest, LoneBeadOnThePlateConvergesToSaturationCharge) {
  // pressed onto the plate again and again (K_r = 0): q → q_sat = 4π ε0 R² Δφ/(e δc)
  RigConfig c = charging_rig();
  c.gravity = 0;
  DemSystem s(c);
  const double r = c.bead_radius();
  s.add_bead(0, 0, r + 1e-6, r);
  const double q_sat = saturation_charge(r, 0.5, c.charging.tunnelling_distance);
  for (int press = 0; press < 10000; ++press) {  // many charging constants
    s.beads().vz[0] = -0.3;  // press in, let the contact push it out, repeat
    run_until(s, 0.01, [&] { return s.beads().vz[0] > 0 && s.wall_slots().contact_area[kPlate][0] == 0; });
    s.beads().z[0] = r + 1e-6;
  }
  EXPECT_NEAR(s.beads().charge[0], q_sat, 0.02 * q_sat);
}

TEST(ChargingTest, PressedGlassBeadsMoveTowardEqualCharge) {
  RigConfig c = charging_rig();
  c.gravity = 0;
  DemSystem s(c);
  const double r = c.bead_radius();
  s.add_bead(0, 0, 0.01, r);
  s.add_bead(0, 0, 0.01 + 2 * r + 1e-6, r);
  const double q = 1e-10;
  s.beads().charge[0] = q;
  double gap = q;
  for (int press = 0; press < 500; ++press) {  // each press moves about δ/4R ≈ 0.05% of the gap
    s.beads().z[0] = 0.01; s.beads().z[1] = 0.01 + 2 * r + 1e-6;
    s.beads().vz[0] = 0.2; s.beads().vz[1] = -0.2;
    run_until(s, 0.01, [&] { return s.beads().vz[0] < 0 && s.neighbours().slots.contact_area[0] == 0; });
    const double now = s.beads().charge[0] - s.beads().charge[1];
    ASSERT_LE(now, gap * (1 + 1e-12)) << "press " << press << ": the difference grew";
    gap = now;
  }
  EXPECT_LT(gap, 0.9 * q) << "the charges should have moved toward each other";
  EXPECT_NEAR(s.beads().charge[0] + s.beads().charge[1], q, 1e-12 * q) << "charge is conserved";
}

TEST(ChargingTest, RelaxationDecaysAtTheModelRateIndependentOfTimeStep) {
  // Δq = −K_r (dt/1 µs)(q_i − q_j) per step: the difference decays as (1 − 2 K_r dt/1µs)^steps
  const double k_r = 1e-3, q0 = 1e-10, duration = 1e-3;
  double finals[2];
  int index = 0;
  for (double dt : {1e-6, 5e-7}) {
    ChargingLaw law{2e-7, k_r, dt};
    double qi = q0, qj = 0;
    for (int step = 0; step < std::lround(duration / dt); ++step) {
      const double dq = law.relaxation(qi, qj);
      qi += dq;
      qj -= dq;
    }
    finals[index++] = qi - qj;
    EXPECT_NEAR(qi - qj, q0 * std::exp(-2 * k_r * duration / 1e-6), 0.01 * q0 * std::exp(-2 * k_r * duration / 1e-6));
  }
  EXPECT_NEAR(finals[0], finals[1], 0.01 * finals[0]);
}

TEST(ChargingTest, ChargeIsConservedInAVibratedChargingBed) {
  RigConfig c;
  c.bed_mass = 8e-3;
  c.settle_time_max = 0.3;
  c.charging.enabled = true;
  c.charging.relaxation_fraction = 1e-4;
  DemSystem s(c);
  build_settled_bed(s, c);
  double largest = 0;
  for (int chunk = 0; chunk < 10; ++chunk) {
    s.run(10000);
    const double total = s.bead_charge() + s.wall_charge()[0] + s.wall_charge()[1] + s.wall_charge()[2] -
                         s.beads().size() * c.charging.initial_charge;
    for (double q : s.beads().charge) largest = std::max(largest, std::abs(q));
    ASSERT_GT(largest, 0.0);
    EXPECT_LE(std::abs(total), 1e-12 * largest) << "after " << (chunk + 1) * 10000 << " steps";
  }
  EXPECT_GT(s.bead_charge(), 0.0);
}

// DemSystem meets the side wall with every bead side by side once a quarter of the bed or more are its
// candidates (a charged bed presses its beads on it): the same contacts must come out as contact by
// contact, bit for bit, forces, torques, springs, areas, charges moved, the wall's account and the counts.
// The 1 g bed (95 beads: whole vector widths and a padded tile of 7) settled, then 40 of its beads put on
// the side wall in a ring above the others, overlapping it by 0–0.2 µm, moving and spinning, the bed
// charged, and shaken for 5 ms on the one path and on the other, the lanes taking the steps where enough
// beads are on the wall. `side_wall_contact_radius`: the wall's curvature in the law (0 flat, the default;
// the lanes have a body for each).
void check_side_wall_lanes(double side_wall_contact_radius) {
  RigConfig c = testing::bed_rig(1e-3, 0.3, true);
  c.side_wall_contact_radius = side_wall_contact_radius;
  DemSystem bed(c), lanes(c), one_by_one(c);
  build_settled_bed(bed, c);
  {
    Beads& b = bed.beads();
    std::mt19937 random(7);
    std::uniform_real_distribution<double> unit(-1, 1);
    const double box = bed.box().radius;
    for (std::size_t i = 0; i < 40; ++i) {  // a ring above the settled layer, its beads moving out onto the wall
      const double angle = 2 * M_PI * double(i) / 40, reach = box - b.radius[i] + 1e-7 * (1 + unit(random));
      b.x[i] = reach * std::cos(angle);
      b.y[i] = reach * std::sin(angle);
      b.z[i] = i % 2 ? 3.5e-3 : 6e-3;
      const double outward = 0.002 * (1.5 + unit(random)), along = 0.01 * unit(random);
      b.vx[i] = outward * std::cos(angle) - along * std::sin(angle);
      b.vy[i] = outward * std::sin(angle) + along * std::cos(angle);
      b.vz[i] = 0.01 * unit(random);
      b.wx[i] = 20 * unit(random);
      b.wy[i] = 20 * unit(random);
      b.wz[i] = 20 * unit(random);
    }
    // charged well over a saturated bed (~1e-10 C a bead): their repulsion keeps the ring on the wall
    for (std::size_t i = 0; i < b.size(); ++i) b.charge[i] = 5e-10 * (1.5 + unit(random));
  }
  testing::restore_each(bed, {&lanes, &one_by_one});
  one_by_one.set_side_wall_lanes(false);
  const CollisionCounters before = lanes.collisions();
  for (int step = 0; step < 5000; ++step) {
    lanes.step();
    one_by_one.step();
    ASSERT_EQ(lanes.deepest_contact().overlap_fraction, one_by_one.deepest_contact().overlap_fraction) << step;
  }
  std::stringstream a, b;
  lanes.save(a);
  one_by_one.save(b);
  EXPECT_TRUE(a.str() == b.str()) << "the two paths' states (checkpoints) differ";
  EXPECT_EQ(lanes.beads().charge, one_by_one.beads().charge);
  EXPECT_EQ(lanes.wall_charge()[kSideWall], one_by_one.wall_charge()[kSideWall]);
  // the test shows something: the lanes took steps, and the side wall met beads and moved charge
  EXPECT_GT(lanes.side_wall_lane_steps(), 100u);
  EXPECT_EQ(one_by_one.side_wall_lane_steps(), 0u);
  const int side = wall_contact_type(kSideWall);
  EXPECT_GT(lanes.collisions().count[side], before.count[side] + 40);
  EXPECT_NE(lanes.collisions().transferred[side], before.transferred[side]);
  EXPECT_NE(lanes.wall_charge()[kSideWall], 0.0);
  ::testing::Test::RecordProperty("lane_steps", std::to_string(lanes.side_wall_lane_steps()));
}

TEST(ChargingTest, TheSideWallInLanesGivesTheContactByContactBits) { check_side_wall_lanes(0.0); }

TEST(ChargingTest, TheCurvedSideWallInLanesGivesTheContactByContactBits) {
  check_side_wall_lanes(-0.025);  // LAMMPS's zcylinder of the 1 g bed's cup, as the cross-check takes it
}

// The worst RMS relative error of the production field against the direct sum at the same instant
// (docs/model.md §4), over `snapshots` instants 1012 steps apart (not a multiple of the refresh interval, so
// that every phase of the extrapolation is seen). The step computes the field before its charge
// exchange: the direct sum takes the charges from before the step, at the positions of the step.
double worst_field_error(DemSystem& s, int snapshots) {
  std::vector<double> ex, ey, ez, held_x, held_y, held_z, charge_before;
  double worst = 0;
  for (int snapshot = 0; snapshot < snapshots; ++snapshot) {
    s.run(1012);
    // (the const view: the mutable one would end the block stepper's interval)
    charge_before = std::as_const(s).beads().charge;
    s.step();
    // the field each bead steps with (the block stepper's flying beads: the one their flights follow)
    s.stepping_field(held_x, held_y, held_z);
    Beads b = std::as_const(s).beads();
    b.charge = charge_before;
    ex.assign(b.size(), 0);
    ey.assign(b.size(), 0);
    ez.assign(b.size(), 0);
    direct_field(b, ex.data(), ey.data(), ez.data());
    worst = std::max(worst, field_error(held_x.data(), held_y.data(), held_z.data(), ex.data(), ey.data(), ez.data(),
                                        b.size())
                                .rms_relative);
  }
  return worst;
}

TEST(FieldTest, ProductionFieldMeetsTheErrorBoundOnAChargedBed) {
  // docs/model.md §4: RMS relative error of E over all beads ≤ 1e-3 against the direct sum at the same
  // instant, on a bed given the strongly inhomogeneous charge of a charging run and then vibrated
  for (double mass : {1e-3, 8e-3}) {
    RigConfig c;
    c.bed_mass = mass;
    c.settle_time_max = 0.3;
    c.charging.enabled = true;
    DemSystem s(c);
    build_settled_bed(s, c);
    Random rng(11);
    for (double& q : s.beads().charge) q = 3e-10 * rng.uniform() * (rng.uniform() < 0.8 ? 1 : -0.3);
    s.run(20000);
    const double worst = worst_field_error(s, 12);
    EXPECT_LE(worst, 1e-3) << mass * 1e3 << " g bed: RMS relative error of E";
    RecordProperty("field_rms_error_" + std::to_string(int(mass * 1e3)) + "g", std::to_string(worst));
  }
}

TEST(FieldTest, ProductionFieldMeetsTheErrorBoundWhileAFreshBedStartsCharging) {
  // the same bound from t = 0 of a charging run, through the first impacts on the plate: each adds a
  // good part of the bed's charge (no extrapolation in time follows that), and each reverses the beads'
  // velocities within a few steps; both with the whole field refreshed at once and with the field split
  // into near and far parts (as in large beds; here forced on the 8 g bed)
  for (int split_beads : {100000000, 500}) {
    DemSystem s = testing::settled_charging_bed_8g(split_beads);
    const double worst = worst_field_error(s, 80);  // 0.08 s: the first impacts
    EXPECT_GT(s.bead_charge(), 0.0);
    EXPECT_EQ(s.field().split(), split_beads < 764);
    EXPECT_LE(worst, 1e-3) << (s.field().split() ? "split" : "whole") << " field: RMS relative error of E";
    RecordProperty(std::string("fresh_field_rms_error_") + (s.field().split() ? "split" : "whole"),
                   std::to_string(worst));
  }
}

TEST(FieldTest, TheBlockSteppersFieldMeetsTheErrorBoundWhileAFreshBedStartsCharging) {
  // the same on the block stepper, whose flying beads follow the field's extrapolation between its
  // updates: at the first impacts of the 8 g bed, where the whole bed lands on the plate at once, the
  // active beads leave the extrapolation, and the interval ends for the field to be summed anew (without
  // that check, 4.7e-3 here); the flights take each charge moved at the contacts from its step on, by its
  // moments (without them, 3.5e-2)
  DemSystem s = testing::settled_charging_bed_8g(100000000, RigConfig::Stepper::block);
  const double worst = worst_field_error(s, 80);
  EXPECT_GT(s.bead_charge(), 0.0);
  EXPECT_GT(s.flight_plan().field_ends, 0u);
  EXPECT_LE(worst, 1e-3) << "block stepper: RMS relative error of E";
  RecordProperty("fresh_field_rms_error_block", std::to_string(worst));
}

TEST(FieldTest, ProductionFieldLeavesTheChargeHistoryUnchanged) {
  // docs/model.md §4: "no measurable change in Q(t)": a 1 g bed charged with the reference path (the direct
  // sum every step, and at every contact) and with the production path, from the same settled bed.
  // The runs part ways (the bed is chaotic) but charge alike: Q(0.4 s) within 5%.
  RigConfig c;
  c.bed_mass = 1e-3;
  c.settle_time_max = 0.3;
  c.charging.enabled = true;
  c.charging.initial_charge = 2e-12;  // a charged bed from the start: the field matters at once
  RigConfig reference = c;
  reference.charging.field.reference = true;
  DemSystem production_bed(c), reference_bed(reference);
  build_settled_bed(production_bed, c);
  build_settled_bed(reference_bed, reference);
  ASSERT_EQ(production_bed.beads().z, reference_bed.beads().z);
  production_bed.run(400000);
  reference_bed.run(400000);
  const double q_production = production_bed.bead_charge(), q_reference = reference_bed.bead_charge();
  const double gained = q_reference - 95 * 2e-12;
  ASSERT_GT(gained, 0.0);
  EXPECT_NEAR(q_production - 95 * 2e-12, gained, 0.05 * gained);
}

TEST(FieldTest, DirectSumMatchesCoulombsLawForTwoCharges) {
  Beads b;
  b.add(0, 0, 0, 1e-3, 2500);
  b.add(0.01, 0, 0, 1e-3, 2500);
  b.charge[0] = 1e-10;
  b.charge[1] = -2e-10;
  double ex[2], ey[2], ez[2];
  direct_field(b, ex, ey, ez);
  EXPECT_NEAR(ex[0], kCoulombConstant * -2e-10 * -0.01 / 1e-6, 1e-9 * std::abs(ex[0]));
  EXPECT_NEAR(ex[1], kCoulombConstant * 1e-10 * 0.01 / 1e-6, 1e-9 * std::abs(ex[1]));
  EXPECT_EQ(ey[0], 0.0);
}

// 764 charged beads in a 30 mm cube, and the same in the pair sum's float arrays (charges × 1e10, the
// kPairLanes spare entries zero)
struct PairSumInput {
  Beads beads;
  std::vector<float> x, y, z, q;
};
PairSumInput random_pair_sum_input() {
  PairSumInput in;
  Random rng(3);
  for (int i = 0; i < 764; ++i) {
    in.beads.add(0.03 * rng.uniform(), 0.03 * rng.uniform(), 0.03 * rng.uniform(), 1e-3, 2500);
    in.beads.charge.back() = 1e-10 * (rng.uniform() < 0.7 ? rng.uniform() : -rng.uniform());
  }
  const std::size_t n = in.beads.size(), padded = n + kPairLanes;
  for (auto* v : {&in.x, &in.y, &in.z, &in.q}) v->assign(padded, 0.f);
  for (std::size_t i = 0; i < n; ++i) {
    in.x[i] = float(in.beads.x[i]);
    in.y[i] = float(in.beads.y[i]);
    in.z[i] = float(in.beads.z[i]);
    in.q[i] = float(in.beads.charge[i] * 1e10);
  }
  return in;
}

TEST(FieldTest, TheSinglePrecisionPairSumIsTheDirectSum) {
  // the production path's all-pairs sum takes each pair once in single precision, in two parts (rows
  // 0..s and s..n) with a column each: against the double-precision direct sum, on 764 charged beads in
  // a 30 mm cube (the rounding of float, ~1e-6 of |E|, far below docs/model.md's 1e-3)
  const PairSumInput in = random_pair_sum_input();
  const Beads& b = in.beads;
  const std::vector<float>&x = in.x, &y = in.y, &z = in.z, &q = in.q;
  const std::size_t n = b.size(), padded = n + kPairLanes;
  std::vector<double> rx(n), ry(n), rz(n), ex(n), ey(n), ez(n);
  std::vector<float> ax(padded, 0.f), ay(padded, 0.f), az(padded, 0.f), bx(padded, 0.f), by(padded, 0.f),
      bz(padded, 0.f);
  const std::size_t split = pair_split(n);
  EXPECT_GT(split, n / 4);
  EXPECT_LT(split, n / 2);
  pair_rows_single(x.data(), y.data(), z.data(), q.data(), n, 0, split, rx.data(), ry.data(), rz.data(), ax.data(),
                   ay.data(), az.data());
  pair_rows_single(x.data(), y.data(), z.data(), q.data(), n, split, n, rx.data(), ry.data(), rz.data(), bx.data(),
                   by.data(), bz.data());
  for (std::size_t i = 0; i < n; ++i) {
    rx[i] = kCoulombConstant * 1e-10 * ((rx[i] + ax[i]) + bx[i]);
    ry[i] = kCoulombConstant * 1e-10 * ((ry[i] + ay[i]) + by[i]);
    rz[i] = kCoulombConstant * 1e-10 * ((rz[i] + az[i]) + bz[i]);
  }
  direct_field(b, ex.data(), ey.data(), ez.data());
  const FieldError error = field_error(rx.data(), ry.data(), rz.data(), ex.data(), ey.data(), ez.data(), n);
  EXPECT_LE(error.rms_relative, 1e-5);
  EXPECT_GT(error.rms_relative, 0.0);  // (it is the float sum, not the double one)
  RecordProperty("rms_error", std::to_string(error.rms_relative));
}

TEST(FieldTest, ThePairSumTakesRowsTwoAtATimeAsOneByOne) {
  // the kernel takes rows in twos, each j loaded once for both: the very sums, bit for bit, of one row
  // at a time (an odd row out goes alone), rows and columns; over all rows, and in the two parts the
  // threads take (the second from an odd row: pair_split(764) = 223), here into the same columns
  const PairSumInput in = random_pair_sum_input();
  const std::size_t n = in.beads.size(), padded = n + kPairLanes, split = pair_split(n);
  ASSERT_EQ(split % 2, 1u);
  auto sum = [&](const std::vector<std::size_t>& bounds, std::vector<double>& row, std::vector<float>& column) {
    row.assign(3 * n, 0.0);
    column.assign(3 * padded, 0.f);
    for (std::size_t p = 0; p + 1 < bounds.size(); ++p)
      pair_rows_single(in.x.data(), in.y.data(), in.z.data(), in.q.data(), n, bounds[p], bounds[p + 1],
                       row.data(), row.data() + n, row.data() + 2 * n, column.data(), column.data() + padded,
                       column.data() + 2 * padded);
  };
  std::vector<std::size_t> rows_one_by_one;
  for (std::size_t i = 0; i <= n; ++i) rows_one_by_one.push_back(i);
  std::vector<double> rows_one;
  std::vector<float> columns_one;
  sum(rows_one_by_one, rows_one, columns_one);
  EXPECT_NE(rows_one[n / 2], 0.0);
  const std::vector<std::vector<std::size_t>> splits = {{0, n}, {0, split, n}};
  for (const std::vector<std::size_t>& bounds : splits) {
    std::vector<double> rows;
    std::vector<float> columns;
    sum(bounds, rows, columns);
    EXPECT_EQ(rows, rows_one) << bounds.size() - 1 << " part(s)";
    for (std::size_t axis = 0; axis < 3; ++axis) {  // (the spare entries past n are scratch)
      const auto two = columns.begin() + axis * padded, one = columns_one.begin() + axis * padded;
      EXPECT_TRUE(std::equal(two, two + n, one)) << bounds.size() - 1 << " part(s), axis " << axis;
    }
  }
}

// A settled bed (charging on, not yet vibrated) of `bed_mass` kg.
DemSystem settled_charging_bed(double tunnelling_distance, double bed_mass) {
  RigConfig c;
  c.bed_mass = bed_mass;
  c.settle_time_max = 0.3;
  c.charging.enabled = true;
  c.charging.tunnelling_distance = tunnelling_distance;
  DemSystem s(c);
  build_settled_bed(s, c);
  return s;
}

// Vibrates `s` for `duration` s; returns Σq (C) every `every` s.
// With split_beads ≤ the bed's beads, the field is split into near and far parts.
std::vector<double> charging_series(DemSystem s, int threads, double duration, double every,
                                    int split_beads = FieldSettings().split_beads) {
  FieldSettings field = RigConfig().charging.field;
  field.threads = threads;
  field.thread_beads = 256;  // the 8 g bed's sums split over the two threads (by default on one)
  field.split_beads = split_beads;
  s.field().configure(field);
  std::vector<double> q;
  const auto chunk = static_cast<std::uint64_t>(std::llround(every / s.time_step()));
  for (double t = 0; t < duration - 1e-12; t += every) {
    s.run(chunk);
    q.push_back(s.bead_charge());
  }
  return q;
}

TEST(ChargingTest, DoublingTheTunnellingDistanceHalvesTheInitialChargingRate) {
  // Δq ∝ 1/δc while the bed is far from saturation: Q after the first 0.4 s, δc against 2δc
  const double q1 = charging_series(settled_charging_bed(2e-7, 1e-3), 1, 0.4, 0.4).back();
  const double q2 = charging_series(settled_charging_bed(4e-7, 1e-3), 1, 0.4, 0.4).back();
  ASSERT_GT(q1, 0.0);
  EXPECT_NEAR(q2 / q1, 0.5, 0.05 * 0.5);
}

TEST(ChargingTest, SameSeedSameChargeHistoryOnOneThreadAndOnTwo) {
  // one thread twice: identical; two threads: the field's halves are summed in the same order, so the
  // run is identical too (stronger than "the same Q(t) within statistical error"). 8 g: the field
  // splits over two threads (charging_series: from 256 beads on).
  const DemSystem bed = settled_charging_bed(2e-7, 8e-3);
  const auto one = charging_series(bed, 1, 0.06, 0.01);
  const auto again = charging_series(bed, 1, 0.06, 0.01);
  const auto two = charging_series(bed, 2, 0.06, 0.01);
  ASSERT_GT(one.back(), 0.0);
  EXPECT_EQ(one, again);
  EXPECT_EQ(one, two);
  // the same with the field split into near and far parts (the near part's targets split too)
  const auto split_one = charging_series(bed, 1, 0.06, 0.01, 500);
  const auto split_two = charging_series(bed, 2, 0.06, 0.01, 500);
  ASSERT_GT(split_one.back(), 0.0);
  EXPECT_EQ(split_one, split_two);
}

}  // namespace
}  // namespace tribo
