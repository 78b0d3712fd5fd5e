// docs/rig.md: the shaker's controller refuses what the hardware cannot do, with the reason, and changes
// the drive phase-continuously, never sooner than its command lead.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/shaker_controller.h"

namespace tribo {
namespace {

RigConfig rig() {
  RigConfig c;
  c.drive.frequency = 20;
  c.drive.amplitude = 1.5e-3;
  return c;
}

TEST(ShakerControllerTest, RefusesWhatTheHardwareCannotDoAndKeepsTheDrive) {
  ShakerController shaker(rig(), 0.02, 1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const struct {
    DriveRequest request;
    const char* reason;
  } cases[] = {
      {{0, nan, 1e-3, 0}, "finite"},      {{0, -5, 1e-3, 0}, "frequency"},   {{0, 20, 0, 0}, "shaker/stop"},
      {{0, 20, 1e-3, -1}, "ramp"},        {{-1, 20, 1e-3, 0}, "t0"},         {{0, 20, 4e-3, 0}, "amplitude"},
      {{0, 300, 1e-4, 0}, "frequency"},   {{0, 40, 2.9e-3, 0}, "relative acceleration"},
  };
  for (const auto& c : cases) {
    const DriveChange change = shaker.set_drive(c.request, 0.5);
    EXPECT_FALSE(change.accepted) << c.reason;
    EXPECT_NE(change.reason.find(c.reason), std::string::npos) << change.reason;
    EXPECT_EQ(change.drive.t0, 0);  // still the initial drive
    EXPECT_EQ(change.drive.frequency, 20);
  }
  EXPECT_EQ(shaker.refusals(), 8);
  EXPECT_EQ(shaker.motion().drives().size(), 1u);
}

TEST(ShakerControllerTest, AcceptedDriveStartsAfterTheLeadAndContinuesThePhase) {
  ShakerController shaker(rig(), 0.02, 1);
  const DriveChange change = shaker.set_drive({0, 25, 1e-3, 0}, 1.0);
  ASSERT_TRUE(change.accepted) << change.reason;
  EXPECT_NEAR(change.drive.t0, 1.02, 1e-12);  // not before now + lead
  const double t0 = change.drive.t0;
  const PlateState before = shaker.motion().at(t0 - 1e-9), after = shaker.motion().at(t0 + 1e-9);
  EXPECT_NEAR(std::remainder(after.phase - before.phase, 2 * M_PI), 0, 1e-6);  // no jump in phase
  EXPECT_EQ(shaker.motion().at(t0 + 0.1).frequency, 25);
  // a request for later is taken as given; one for before the scheduled drive waits for it
  EXPECT_NEAR(shaker.set_drive({3.0, 20, 1e-3, 0}, 1.0).drive.t0, 3.0, 1e-12);
  EXPECT_NEAR(shaker.set_drive({0, 20, 1.2e-3, 0}, 1.0).drive.t0, 3.0, 1e-12);
}

TEST(ShakerControllerTest, StopRestsThePlateAndStartResumesTheLastDrive) {
  ShakerController shaker(rig(), 0.02, 1);
  const DriveChange stop = shaker.stop(2.0);
  ASSERT_TRUE(stop.accepted);
  EXPECT_FALSE(stop.drive.enabled);
  EXPECT_EQ(shaker.motion().at(2.5).amplitude, 0);  // after the one-period ramp
  const DriveChange start = shaker.start(3.0);
  EXPECT_TRUE(start.drive.enabled);
  EXPECT_NEAR(start.drive.t0, 3.02, 1e-12);
  EXPECT_EQ(shaker.motion().at(3.5).amplitude, 1.5e-3);
  EXPECT_EQ(shaker.motion().at(3.5).frequency, 20);
}

// The largest step of the plate between two instants dt apart over [from, to].
double largest_step(const ShakerMotion& motion, double from, double to, double dt) {
  double worst = 0;
  for (double t = from; t < to; t += dt)
    worst = std::max(worst, std::abs(motion.at(t + dt).displacement - motion.at(t).displacement));
  return worst;
}

TEST(ShakerControllerTest, StopAndStartMoveThePlateWithoutAJump) {
  // a jump of z_p would drive the plate through the beads resting on it
  ShakerController shaker(rig(), 0.02, 1);
  const double a_omega = 1.5e-3 * 2 * M_PI * 20, dt = 1e-6;  // m/s, s
  const double stop = shaker.stop(1.0137).drive.t0;  // mid-cycle, where A sin(theta) is far from 0
  EXPECT_LT(largest_step(shaker.motion(), stop - 1e-3, stop + 0.1, dt), 1.5 * a_omega * dt);
  EXPECT_EQ(shaker.motion().at(stop + 0.06).displacement, 0);  // at rest after the ramp
  const double start = shaker.start(2.0071).drive.t0;
  EXPECT_LT(largest_step(shaker.motion(), start - 1e-3, start + 0.1, dt), 1.5 * a_omega * dt);
  EXPECT_NEAR(shaker.motion().at(start + 0.2).amplitude, 1.5e-3, 1e-15);
}

TEST(ShakerControllerTest, SensorNoiseHasItsStandardDeviationOnTheDisplacementOnly) {
  RigConfig c = rig();
  c.sensor_noise = 1e-6;
  ShakerController shaker(c, 0.02, 3);
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double t = k * 1e-3;
    const PlateState sensed = shaker.sense(t), true_state = shaker.motion().at(t);
    EXPECT_EQ(sensed.velocity, true_state.velocity);
    const double e = sensed.displacement - true_state.displacement;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(sd, 1e-6, 0.03e-6);
  EXPECT_NEAR(mean, 0, 4e-6 / std::sqrt(double(n)));
}

}  // namespace
}  // namespace tribo
