// docs/model.md §3 and docs/rig.md: the drive and its phase-continuous changes.
#include <gtest/gtest.h>

#include <cmath>

#include "core/shaker.h"

namespace tribo {
namespace {

TEST(ShakerTest, SinusoidalMotionWithAmplitudeAndFrequency) {
  ShakerMotion m;
  ShakerDrive d;
  d.t0 = 0; d.frequency = 20; d.amplitude = 1.5e-3; d.phase = 0.3;
  m.apply(d);
  const double w = 2 * M_PI * 20;
  for (double t : {0.0, 0.0123, 0.5, 7.77}) {
    const PlateState p = m.at(t);
    EXPECT_NEAR(p.displacement, 1.5e-3 * std::sin(w * t + 0.3), 1e-12);
    EXPECT_NEAR(p.velocity, 1.5e-3 * w * std::cos(w * t + 0.3), 1e-9);
    EXPECT_NEAR(p.acceleration, -1.5e-3 * w * w * std::sin(w * t + 0.3), 1e-6);
  }
  EXPECT_EQ(m.at(-1).displacement, 0.0) << "before the first drive the plate rests";
}

TEST(ShakerTest, FrequencyChangeIsPhaseContinuous) {
  ShakerMotion m;
  ShakerDrive d;
  d.frequency = 20; d.amplitude = 1e-3;
  m.apply(d);
  const double t0 = 0.1234;
  m.apply(m.continued(t0, true, 35, 1e-3, 0));
  const double eps = 1e-9;
  EXPECT_NEAR(m.at(t0 - eps).displacement, m.at(t0 + eps).displacement, 1e-9);
  EXPECT_EQ(m.at(t0 + eps).frequency, 35);
  EXPECT_EQ(m.at(t0 - eps).frequency, 20);
}

TEST(ShakerTest, AmplitudeRampIsContinuousAndReachesTarget) {
  ShakerMotion m;
  ShakerDrive d;
  d.frequency = 20; d.amplitude = 1e-3;
  m.apply(d);
  const double t0 = 0.2;
  m.apply(m.continued(t0, true, 20, 2e-3, 0.5));
  const double eps = 1e-9;
  EXPECT_NEAR(m.at(t0 - eps).displacement, m.at(t0 + eps).displacement, 1e-9);
  EXPECT_NEAR(m.at(t0 + 0.25).amplitude, 1.5e-3, 1e-12) << "half-way through the ramp";
  EXPECT_NEAR(m.at(t0 + 0.6).amplitude, 2e-3, 1e-15);
  // velocity is the derivative of displacement, ramp included
  const double t = t0 + 0.1, h = 1e-7;
  EXPECT_NEAR(m.at(t).velocity, (m.at(t + h).displacement - m.at(t - h).displacement) / (2 * h), 1e-6);
}

TEST(ShakerTest, DisabledDriveRampsDownAndRests) {
  ShakerMotion m;
  ShakerDrive d;
  d.frequency = 20; d.amplitude = 1e-3;
  m.apply(d);
  m.apply(m.continued(1.0, false, 20, 1e-3, 0.1));
  EXPECT_EQ(m.at(1.2).displacement, 0.0);
  EXPECT_EQ(m.at(1.2).velocity, 0.0);
}

TEST(ShakerTest, DrivesMustNotGoBackInTime) {
  ShakerMotion m;
  ShakerDrive d;
  d.t0 = 1.0;
  m.apply(d);
  d.t0 = 0.5;
  EXPECT_THROW(m.apply(d), std::invalid_argument);
}

}  // namespace
}  // namespace tribo
