// The step guards (step_guard.h): each fault is found, the bead named, and a sound state passes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/checkpoint_file.h"
#include "core/step_guard.h"
#include "rig_fixture.h"

namespace tribo {
namespace {

class StepGuardTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = testing::bed_rig(1e-3, 0.2, true);
    system_ = std::make_unique<DemSystem>(config_);
    build_settled_bed(*system_, config_);
    system_->run(2000);
  }
  RigConfig config_;
  std::unique_ptr<DemSystem> system_;
};

TEST_F(StepGuardTest, SoundVibratedBedPasses) {
  for (int k = 0; k < 2000; ++k) {
    system_->step();
    ASSERT_FALSE(check_state(*system_, StepLimits()).has_value()) << check_state(*system_, StepLimits())->message();
  }
}

TEST_F(StepGuardTest, NanInOneBeadIsFoundAndNamed) {
  system_->beads().vx[13] = std::nan("");
  system_->step();  // drifts bead 13 to x = NaN; with charging, the field then spreads NaN to every velocity
  const std::optional<StepFault> fault = check_state(*system_, StepLimits());
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->what, "non-finite state");
  EXPECT_EQ(fault->bead, 13) << fault->message();
  EXPECT_EQ(fault->step, system_->step_count());
  EXPECT_NE(fault->message().find("x is nan"), std::string::npos) << fault->message();
}

TEST_F(StepGuardTest, BeadOutsideTheBoxIsFound) {
  // (the guards read what the last step's drift surveyed: a bead moved by hand is seen after a step)
  DemSystem beyond_the_wall = *system_;
  beyond_the_wall.beads().x[4] = 2 * config_.box_radius;
  beyond_the_wall.step();
  const std::optional<StepFault> fault = check_state(beyond_the_wall, StepLimits());
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->what, "left the box");
  EXPECT_EQ(fault->bead, 4);
  DemSystem under_the_plate = *system_;
  under_the_plate.beads().z[9] = -0.01;  // below the plate by five diameters
  under_the_plate.step();
  const std::optional<StepFault> below = check_state(under_the_plate, StepLimits());
  ASSERT_TRUE(below.has_value());
  EXPECT_EQ(below->bead, 9);
  EXPECT_NE(below->detail.find("below the plate"), std::string::npos) << below->detail;
  // a checkpoint restored (no step since) is scanned bead by bead
  std::stringstream saved;
  under_the_plate.save(saved);
  DemSystem restored(config_);
  restored.restore(saved);
  ASSERT_EQ(restored.drift_survey(), nullptr);
  const std::optional<StepFault> scanned = check_state(restored, StepLimits());
  ASSERT_TRUE(scanned.has_value());
  EXPECT_EQ(scanned->bead, 9);
}

TEST_F(StepGuardTest, OverlapDeeperThanTheBoundIsFound) {
  // bead 2 pressed 10% of its diameter into the plate: the next force computation sees it
  Beads& b = system_->beads();
  b.z[2] = system_->plate().displacement + 0.8 * b.radius[2];
  b.vx[2] = b.vy[2] = b.vz[2] = 0;
  system_->step();
  const std::optional<StepFault> fault = check_state(*system_, StepLimits());
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->what, "overlap too deep");
  EXPECT_EQ(fault->bead, 2) << fault->message();
  EXPECT_NE(fault->detail.find("the plate"), std::string::npos) << fault->detail;
  // the same overlap under a looser bound passes
  StepLimits loose;
  loose.max_overlap_fraction = 0.2;
  EXPECT_FALSE(check_state(*system_, loose).has_value());
}

TEST_F(StepGuardTest, StateBeforeTheFaultIsTheStateOneStepBefore) {
  // the stepper replays from its last good copy: the checkpoint equals an untouched run's state at the
  // step before the fault, bit for bit, with charging on
  DemSystem untouched = *system_;
  GuardedStepper stepper(*system_, StepLimits(), 1000);
  for (int k = 0; k < 2500; ++k) ASSERT_FALSE(stepper.step().has_value());
  system_->beads().vx[5] = std::nan("");
  const std::optional<StepFault> fault = stepper.step();
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->bead, 5);
  const std::string path = ::testing::TempDir() + "state_before_fault.checkpoint";
  stepper.write_state_before_fault(path);
  untouched.run(2500);
  DemSystem back(config_);
  read_checkpoint(back, path);
  EXPECT_EQ(back.step_count(), untouched.step_count());
  EXPECT_EQ(back.beads().x, untouched.beads().x);
  EXPECT_EQ(back.beads().vx, untouched.beads().vx);
  EXPECT_EQ(back.beads().charge, untouched.beads().charge);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace tribo
