// docs/rig.md: the Faraday cup and electrometer, as an instrument reads the bed's true charge.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/electrometer.h"

namespace tribo {
namespace {

// Feeds a constant true charge q every 10 ms from 0 to `until`, collecting the periodic readings.
std::vector<ElectrometerReading> read_constant(Electrometer& meter, double q, double until) {
  std::vector<ElectrometerReading> all;
  for (int k = 0; k * 0.01 <= until + 1e-12; ++k) {
    meter.input(k * 0.01, q, 1e-3);
    for (const ElectrometerReading& r : meter.due(k * 0.01)) all.push_back(r);
  }
  return all;
}

TEST(ElectrometerTest, DefaultInstrumentReadsTheTrueChargeAtItsRate) {
  Electrometer meter(ElectrometerConfig{}, 1e-3, false, 1);
  const auto readings = read_constant(meter, 3e-9, 1.0);
  ASSERT_EQ(readings.size(), 11u);  // 10 Hz over [0, 1] s
  for (std::size_t k = 0; k < readings.size(); ++k) {
    EXPECT_NEAR(readings[k].time, 0.1 * k, 1e-12);
    EXPECT_EQ(readings[k].charge, 3e-9);
    EXPECT_DOUBLE_EQ(readings[k].specific_charge, 3e-6);
    EXPECT_TRUE(readings[k].valid);
    EXPECT_FALSE(readings[k].overrange);
  }
}

TEST(ElectrometerTest, ReadingHoldsTheLatestInputAtOrBeforeItsTime) {
  Electrometer meter(ElectrometerConfig{}, 1e-3, false, 1);
  meter.input(0.0, 1e-9, 1e-3);
  meter.input(0.05, 2e-9, 1e-3);
  meter.input(0.1, 3e-9, 1e-3);
  meter.input(0.15, 4e-9, 1e-3);
  const auto readings = meter.due(0.15);
  ASSERT_EQ(readings.size(), 2u);
  EXPECT_EQ(readings[0].charge, 1e-9);  // t = 0
  EXPECT_EQ(readings[1].charge, 3e-9);  // t = 0.1, not the later 4e-9
}

TEST(ElectrometerTest, ReadingWaitsForItsInputUntilStaleThenIsInvalid) {
  ElectrometerConfig c;
  c.stale_after = 0.5;
  Electrometer meter(c, 1e-3, false, 1);
  meter.input(0.0, 1e-9, 1e-3);
  EXPECT_EQ(meter.due(0.0).size(), 1u);
  EXPECT_TRUE(meter.due(0.3).empty());  // the 0.1 s reading waits: its bed/charge may still be on its way
  const auto late = meter.due(0.65);    // past 0.1 + 0.5: the 0.1 s reading comes, holding the last charge
  ASSERT_FALSE(late.empty());
  EXPECT_NEAR(late[0].time, 0.1, 1e-12);
  EXPECT_TRUE(late[0].valid);           // 0.1 s after the last input: still within stale_after
  const auto later = meter.due(5.0);
  ASSERT_FALSE(later.empty());
  EXPECT_FALSE(later.back().valid);     // long after the last input
  EXPECT_TRUE(meter.stale(5.0));
}

TEST(ElectrometerTest, OverRangeIsClippedAndFlagged) {
  ElectrometerConfig c;
  c.range = 1e-9;
  Electrometer meter(c, 1e-3, false, 1);
  const auto readings = read_constant(meter, -5e-9, 0.0);
  ASSERT_EQ(readings.size(), 1u);
  EXPECT_TRUE(readings[0].overrange);
  EXPECT_EQ(readings[0].charge, -1e-9);
  EXPECT_EQ(meter.overranges(), 1u);
}

TEST(ElectrometerTest, ResolutionRoundsToItsMultiples) {
  ElectrometerConfig c;
  c.resolution = 1e-11;
  Electrometer meter(c, 1e-3, false, 1);
  const auto readings = read_constant(meter, 3.14159e-10, 0.0);
  EXPECT_NEAR(readings[0].charge, 3.1e-10, 1e-24);
}

TEST(ElectrometerTest, NoiseHasItsStandardDeviationAndNoBias) {
  ElectrometerConfig c;
  c.rate = 1000;
  c.noise = 1e-11;
  Electrometer meter(c, 1e-3, false, 7);
  meter.input(0, 1e-9, 1e-3);
  std::vector<double> q;
  for (int k = 1; k <= 20000; ++k) {
    meter.input(k * 1e-3, 1e-9, 1e-3);
    for (const ElectrometerReading& r : meter.due(k * 1e-3)) q.push_back(r.charge - 1e-9);
  }
  double mean = 0, var = 0;
  for (double x : q) mean += x;
  mean /= q.size();
  for (double x : q) var += (x - mean) * (x - mean);
  const double sd = std::sqrt(var / (q.size() - 1));
  EXPECT_NEAR(sd, 1e-11, 0.03e-11);
  EXPECT_NEAR(mean, 0, 4 * 1e-11 / std::sqrt(double(q.size())));
}

TEST(ElectrometerTest, OffsetAndDriftAddUpAndZeroingNullsWhatCameBefore) {
  ElectrometerConfig c;
  c.offset = 2e-10;
  c.drift = 1e-10;  // C/s
  Electrometer meter(c, 1e-3, false, 1);
  auto readings = read_constant(meter, 1e-9, 2.0);
  EXPECT_NEAR(readings.back().charge, 1e-9 + 2e-10 + 1e-10 * 2.0, 1e-21);
  meter.zero(2.0);
  EXPECT_NEAR(meter.measure(2.0).charge, 1e-9, 1e-21);         // offset and drift so far are gone
  EXPECT_NEAR(meter.measure(3.0).charge, 1e-9 + 1e-10, 1e-21);  // the drift after is not
}

TEST(ElectrometerTest, BedMassComesWithTheInputUnlessTheBedWasWeighed) {
  Electrometer simulated(ElectrometerConfig{}, 1e-3, false, 1);
  simulated.input(0, 4e-9, 2e-3);
  EXPECT_DOUBLE_EQ(simulated.due(0)[0].specific_charge, 2e-6);
  Electrometer weighed(ElectrometerConfig{}, 1e-3, true, 1);
  weighed.input(0, 4e-9, 2e-3);
  const ElectrometerReading r = weighed.due(0)[0];
  EXPECT_DOUBLE_EQ(r.bed_mass, 1e-3);
  EXPECT_DOUBLE_EQ(r.specific_charge, 4e-6);
}

TEST(ElectrometerTest, PourReadsNowWithoutDisturbingThePeriodicReadings) {
  Electrometer meter(ElectrometerConfig{}, 1e-3, false, 1);
  meter.input(0, 1e-9, 1e-3);
  ASSERT_EQ(meter.due(0).size(), 1u);
  const ElectrometerReading pour = meter.measure(0.05);
  EXPECT_NEAR(pour.time, 0.05, 1e-15);
  EXPECT_EQ(pour.charge, 1e-9);
  meter.input(0.1, 2e-9, 1e-3);
  const auto next = meter.due(0.1);
  ASSERT_EQ(next.size(), 1u);
  EXPECT_NEAR(next[0].time, 0.1, 1e-12);
}

}  // namespace
}  // namespace tribo
