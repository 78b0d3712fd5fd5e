// docs/rig.md: every configuration error stops with one message naming key, value, range and file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "core/config.h"

#ifndef TRIBO_SOURCE_DIR
#define TRIBO_SOURCE_DIR "."
#endif

namespace tribo {
namespace {

// A file of this process's own: ctest runs the tests in parallel processes sharing TempDir().
std::string write_yaml(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + std::to_string(getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}

// The message of the ConfigError that loading (and validating) `text` throws; "" if none.
std::string refusal(const std::string& text) {
  const std::string path = write_yaml("rig_test.yaml", text);
  std::string message;
  try {
    validate(load_config(path));
  } catch (const ConfigError& e) {
    message = e.what();
  }
  std::remove(path.c_str());
  return message;
}

TEST(ConfigTest, ShippedConfigurationLoadsAndMatchesModel) {
  const std::string dir = TRIBO_SOURCE_DIR;
  const RigConfig c = load_config(dir + "/config/rig.yaml", dir + "/config/charging.yaml");
  EXPECT_NO_THROW(validate(c));
  EXPECT_EQ(c.bead_count(), 95);
  EXPECT_DOUBLE_EQ(c.bead_bead.restitution, 0.91);
  EXPECT_DOUBLE_EQ(c.bead_box.friction, 0.23);
  EXPECT_DOUBLE_EQ(c.drive.frequency, 20);
  // the calibrated rig (tribo_calibrate, docs/model.md §7; README, Reproducing the study)
  EXPECT_DOUBLE_EQ(c.charging.tunnelling_distance, 1.76e-7);
  EXPECT_DOUBLE_EQ(c.charging.relaxation_fraction, 2.88e-8);
}

TEST(ConfigTest, ShippedConfigurationWarnsOfNothing) {
  // a newcomer's first run prints no false alarm
  const std::string dir = TRIBO_SOURCE_DIR;
  EXPECT_EQ(validate(load_config(dir + "/config/rig.yaml", dir + "/config/charging.yaml")), "");
}

TEST(ConfigTest, ContactResolvedInFewerThanSixStepsIsWarnedAbout) {
  const std::string dir = TRIBO_SOURCE_DIR;
  RigConfig c = load_config(dir + "/config/rig.yaml");
  c.time_step = 1.05 * shortest_contact_duration(c) / kMinContactSteps;  // allowed, but under-resolved
  const std::string warning = validate(c);
  EXPECT_NE(warning.find("the stiffest contact lasts"), std::string::npos) << warning;
  EXPECT_NE(warning.find("restitution"), std::string::npos) << warning;
}

TEST(ConfigTest, UnknownKeyIsRefusedByName) {
  const std::string m = refusal("shaker:\n  frequncy: 20\n");
  EXPECT_NE(m.find("shaker.frequncy"), std::string::npos) << m;
  EXPECT_NE(m.find("not a known key"), std::string::npos) << m;
  EXPECT_NE(m.find("frequency"), std::string::npos) << "should list the allowed keys: " << m;
  EXPECT_NE(m.find("rig_test.yaml"), std::string::npos) << "should name the file: " << m;
}

TEST(ConfigTest, WrongTypeIsRefused) {
  const std::string m = refusal("bed:\n  mass: heavy\n");
  EXPECT_NE(m.find("bed.mass = heavy"), std::string::npos) << m;
  EXPECT_NE(m.find("not a number"), std::string::npos) << m;
  EXPECT_NE(refusal("box:\n  lid:\n    enabled: 3\n").find("not true or false"), std::string::npos);
  EXPECT_NE(refusal("bed: 5\n").find("not a map"), std::string::npos);
}

TEST(ConfigTest, OutOfRangeValueIsRefusedWithTheRange) {
  const std::string m = refusal("contacts:\n  bead_box: {friction: 0.2, restitution: 1.5}\n");
  EXPECT_NE(m.find("contacts.bead_box.restitution = 1.5"), std::string::npos) << m;
  EXPECT_NE(m.find("allowed: 0 < value <= 1"), std::string::npos) << m;
  EXPECT_NE(refusal("gravity: -9.81\n").find("out of range"), std::string::npos);
  EXPECT_NE(refusal("integration:\n  time_step: .nan\n").find("integration.time_step"), std::string::npos);
}

TEST(ConfigTest, BlockStepperTakesAPowerOfTwoAndNamesTheStepper) {
  const std::string m = refusal("integration:\n  stepper: block\n  block_steps: 48\n");
  EXPECT_NE(m.find("integration.block_steps = 48 is not a power of two"), std::string::npos) << m;
  EXPECT_EQ(refusal("integration:\n  stepper: block\n  block_steps: 128\n"), "");
  EXPECT_NE(refusal("integration:\n  stepper: adaptive\n").find("integration.stepper"), std::string::npos);
}

TEST(ConfigTest, TooLargeTimeStepIsRefusedWithTheLimit) {
  const std::string m = refusal("integration:\n  time_step: 5.0e-6\n");
  RigConfig c;
  EXPECT_NE(m.find("integration.time_step = 5e-06"), std::string::npos) << m;
  EXPECT_NE(m.find("allowed: <="), std::string::npos) << m;
  EXPECT_LT(time_step_limit(c), 5e-6);
  EXPECT_GT(time_step_limit(c), 1e-6) << "the default step must be accepted";
}

TEST(ConfigTest, BedThatDoesNotFitIsRefused) {
  const std::string m = refusal("bed:\n  mass: 0.2\n");
  EXPECT_NE(m.find("does not fit"), std::string::npos) << m;
  EXPECT_NE(m.find("allowed: bed.mass <="), std::string::npos) << m;
  EXPECT_NE(refusal("box:\n  lid: {enabled: true, height: 0.003}\nbed:\n  mass: 0.008\n").find("does not fit"),
            std::string::npos);
  EXPECT_NE(refusal("bed:\n  mass: 1.0e-6\n").find("makes no bead"), std::string::npos);
}

TEST(ConfigTest, DriveOutsideEnvelopeIsRefused) {
  EXPECT_NE(refusal("shaker:\n  amplitude: 0.005\n").find("amplitude"), std::string::npos);
  EXPECT_NE(refusal("shaker:\n  frequency: 60\n").find("relative acceleration"), std::string::npos);
}

TEST(ConfigTest, CommandLineOverridesAreCheckedLikeTheFile) {
  const std::string path = write_yaml("rig_empty.yaml", "{}\n");
  EXPECT_DOUBLE_EQ(load_config(path, "", {{"bed.mass", "0.008"}}).bed_mass, 0.008);
  try {
    load_config(path, "", {{"bed.mas", "0.008"}});
    ADD_FAILURE() << "a misspelt override must be refused";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bed.mas"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(ConfigTest, MissingFileIsRefused) {
  try {
    load_config("/nonexistent/rig.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rig.yaml"), std::string::npos);
  }
}

}  // namespace
}  // namespace tribo

namespace tribo {
namespace {

TEST(ConfigTest, SetTakesKeyEqualsValueOnly) {
  Override o;
  ASSERT_TRUE(parse_override("shaker.amplitude=0.001", o));
  EXPECT_EQ(o.key, "shaker.amplitude");
  EXPECT_EQ(o.value, "0.001");
  ASSERT_TRUE(parse_override("charging.external_field=[0, 0, 1e5]", o));
  EXPECT_EQ(o.value, "[0, 0, 1e5]");
  EXPECT_FALSE(parse_override("shaker.amplitude", o));
  EXPECT_FALSE(parse_override("=0.001", o));
}

}  // namespace
}  // namespace tribo
