// docs/model.md §8: bed generation, settling, determinism; the neighbour list; no allocation per step.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "core/bed.h"
#include "rig_fixture.h"

// Counts heap allocations, to check the promise that a step allocates nothing.
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace tribo {
namespace {

TEST(BedTest, BeadCountFollowsBedMass) {
  RigConfig c;
  c.bed_mass = 1e-3;
  EXPECT_EQ(c.bead_count(), 95);
  c.bed_mass = 8e-3;
  EXPECT_EQ(c.bead_count(), 764);
}

TEST(BedTest, SettledEightGramBedHasNoOverlapAboveOnePercent) {
  RigConfig c;
  c.bed_mass = 8e-3;
  DemSystem s(c);
  const SettleReport report = build_settled_bed(s, c);
  EXPECT_TRUE(report.settled) << "RMS speed " << report.rms_speed << " m/s after " << report.duration << " s";
  EXPECT_EQ(s.beads().size(), 764u);
  EXPECT_LT(max_overlap(s), 0.01 * c.bead_diameter);
  for (std::size_t i = 0; i < s.beads().size(); ++i) {
    ASSERT_GT(s.beads().z[i], 0.0) << "bead " << i << " fell through the plate";
    ASSERT_LT(std::hypot(s.beads().x[i], s.beads().y[i]), c.box_radius) << "bead " << i << " left the box";
  }
}

TEST(BedTest, SameSeedGivesTheSameRunBitForBit) {
  RigConfig c;
  c.bed_mass = 1e-3;
  c.settle_time_max = 0.3;
  auto run = [&](std::uint64_t seed) {
    c.seed = seed;
    DemSystem s(c);
    build_settled_bed(s, c);
    s.run(50000);  // 50 ms of vibration
    return s.beads();
  };
  const Beads a = run(3), b = run(3), other = run(4);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.z, b.z);
  EXPECT_EQ(a.vz, b.vz);
  EXPECT_EQ(a.wx, b.wx);
  EXPECT_NE(a.z, other.z) << "another seed must give another bed";
}

TEST(NeighbourListTest, ListHoldsEveryPairInContact) {
  // after a stretch of vibration, every overlapping pair found by brute force is in the list
  RigConfig c;
  c.bed_mass = 8e-3;  // several layers: pairs in contact from the start
  c.settle_time_max = 0.3;
  DemSystem s(c);
  build_settled_bed(s, c);
  const Beads& b = s.beads();
  const NeighbourList& nl = s.neighbours();
  int contacts = 0;
  for (int round = 0; round < 20; ++round) {
    s.run(5000);
    for (std::size_t i = 0; i < b.size(); ++i)
      for (std::size_t j = i + 1; j < b.size(); ++j) {
        const double d = std::sqrt((b.x[j] - b.x[i]) * (b.x[j] - b.x[i]) + (b.y[j] - b.y[i]) * (b.y[j] - b.y[i]) +
                                   (b.z[j] - b.z[i]) * (b.z[j] - b.z[i]));
        if (d >= b.radius[i] + b.radius[j]) continue;
        ++contacts;
        bool listed = false;
        for (int k = nl.first[i]; k < nl.first[i + 1]; ++k) listed |= nl.neighbour[k] == int(j);
        ASSERT_TRUE(listed) << "pair " << i << "-" << j << " overlaps but is not listed";
      }
  }
  EXPECT_GT(contacts, 0);
  EXPECT_GT(nl.builds(), 1u) << "the list should have been rebuilt as the beads moved";
}

TEST(AllocationTest, VibratedBedStepsAllocateNothing) {
  RigConfig c;
  c.bed_mass = 8e-3;
  c.settle_time_max = 0.3;
  DemSystem s(c);
  build_settled_bed(s, c);
  s.run(20000);  // let the lists reach their working size
  const std::uint64_t builds = s.neighbours().builds();
  const long before = g_allocations.load();
  s.run(100000);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(s.neighbours().builds(), builds) << "the measured stretch should include list rebuilds";
}

TEST(AllocationTest, BlockStepperAllocatesNothing) {
  // its plans reuse their arrays: a charging 8 g bed on the block stepper, once they have grown
  RigConfig c = testing::bed_rig(8e-3, 0.3, true);
  c.stepper = RigConfig::Stepper::block;
  DemSystem s(c);
  build_settled_bed(s, c);
  s.run(40000);
  const std::uint64_t plans = s.flight_plan().plans;
  const long before = g_allocations.load();
  s.run(30000);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(s.flight_plan().plans, plans + 400) << "the measured stretch should make plans";
}

TEST(AllocationTest, ChargingBedStepsAllocateNothing) {
  // the production field too: its refreshes, moved charges and (forced on this bed) near/far split
  for (int split_beads : {100000000, 500}) {
    DemSystem s = testing::settled_charging_bed_8g(split_beads);
    s.run(20000);
    const std::uint64_t refreshes = s.field().refreshes(), moved = s.field().moved_sources();
    const long before = g_allocations.load();
    s.run(30000);
    EXPECT_EQ(g_allocations.load() - before, 0) << (s.field().split() ? "split" : "whole") << " field";
    EXPECT_GT(s.field().refreshes(), refreshes);
    EXPECT_GT(s.field().moved_sources(), moved) << "the measured stretch should add moved charges";
  }
}

}  // namespace
}  // namespace tribo
