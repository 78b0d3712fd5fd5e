// The simulator's checkpoint (docs/rig.md ~save_checkpoint): the full state, to a file and back.
#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <vector>

#include "core/bed.h"
#include "core/checkpoint_file.h"
#include "core/dem.h"
#include "rig_fixture.h"

namespace tribo {
namespace {

// A system restored from `saved` and `original` both run `steps` more: the same plate and beads, bit for bit.
void expect_restored_run_continues_alike(DemSystem& original, const RigConfig& c, std::istream& saved,
                                         std::uint64_t steps) {
  DemSystem back(c);
  back.restore(saved);
  original.run(steps);
  back.run(steps);
  EXPECT_EQ(back.plate().displacement, original.plate().displacement);
  EXPECT_EQ(back.beads().x, original.beads().x);
  EXPECT_EQ(back.beads().z, original.beads().z);
  EXPECT_EQ(back.beads().wz, original.beads().wz);
}

TEST(CheckpointTest, RestoredRunContinuesBitForBit) {
  // mechanics only: a vibrated 8 g bed saved mid-run and restored into a new system continues exactly
  // as the uninterrupted run (contacts, neighbour list, drives and all)
  const RigConfig c = testing::bed_rig(8e-3);
  DemSystem original(c);
  build_settled_bed(original, c);
  original.run(20000);
  original.apply_drive(original.shaker().continued(original.time() + 0.002, true, 25, 1.2e-3, 0.01));
  original.run(1000);
  std::stringstream checkpoint;
  original.save(checkpoint);
  original.run(30000);

  DemSystem restored(c);
  restored.restore(checkpoint);
  restored.run(30000);
  EXPECT_EQ(restored.time(), original.time());
  EXPECT_EQ(restored.beads().x, original.beads().x);
  EXPECT_EQ(restored.beads().z, original.beads().z);
  EXPECT_EQ(restored.beads().vz, original.beads().vz);
  EXPECT_EQ(restored.beads().wx, original.beads().wx);
  EXPECT_EQ(restored.plate().frequency, 25);
  EXPECT_EQ(restored.collisions().count[kBeadBead], original.collisions().count[kBeadBead]);
}

TEST(CheckpointTest, ChargesAndWallAccountsSurviveTheRoundTrip) {
  const RigConfig c = testing::bed_rig(1e-3, 0.3, true);
  DemSystem s(c);
  build_settled_bed(s, c);
  s.run(50000);
  std::stringstream checkpoint;
  s.save(checkpoint);
  DemSystem back(c);
  back.restore(checkpoint);
  EXPECT_EQ(back.beads().charge, s.beads().charge);
  for (int w = 0; w < kWallCount; ++w) EXPECT_EQ(back.wall_charge()[w], s.wall_charge()[w]);
  EXPECT_GT(back.bead_charge(), 0.0);
}

TEST(CheckpointTest, VersionOneCheckpointStillLoads) {
  // version 1 carried a seventh, always-zero value per pair contact, and its drives no start amplitude
  // (rebuilt from rest); a run saved then restores the same
  // (an 8 g bed: two layers, so pairs are in contact; mechanics only, which restores bit for bit)
  const RigConfig c = testing::bed_rig(8e-3);
  DemSystem s(c);
  build_settled_bed(s, c);
  s.run(300);
  std::stringstream now;
  s.save(now);
  std::istringstream in(now.str());
  std::ostringstream old;
  std::string word;
  std::getline(in, word);
  ASSERT_EQ(word, "tribo_rig_checkpoint 3");
  old << "tribo_rig_checkpoint 1\n";
  // a record of `per` values per item, rewritten with `old_per` (dropping the extra value, or adding a 0)
  auto rewrite = [&](std::size_t per, std::size_t old_per) {
    std::size_t n;
    in >> n;
    old << word << ' ' << n / per * old_per << '\n';
    for (std::size_t k = 0; k < n; ++k) {
      in >> word;
      if (k % per < old_per) old << word << '\n';
      if (old_per > per && k % per == per - 1) old << "0\n";
    }
    return n;
  };
  std::size_t pair_values = 0;
  while (in >> word) {
    if (word == "drives")  // version 3: seven values per drive, the last the start amplitude
      rewrite(7, 6);
    else if (word == "pair_contacts")  // version 1: a seventh value per contact, always 0
      pair_values = rewrite(6, 7);
    else
      old << word << '\n';
  }
  ASSERT_GT(pair_values, 0u);
  std::istringstream old_in(old.str());
  expect_restored_run_continues_alike(s, c, old_in, 2000);
}

TEST(CheckpointTest, ManyDriveChangesKeepAShortListAndRestoreMidRamp) {
  // a rig commanded every millisecond forgets the drives superseded before now; a checkpoint taken in the
  // middle of a ramp (its start amplitude from a forgotten drive) restores bit for bit
  const RigConfig c = testing::bed_rig(1e-3);
  DemSystem s(c);
  build_settled_bed(s, c);
  for (int k = 0; k < 500; ++k) {
    s.apply_drive(s.shaker().continued(s.time() + 0.002, true, 20, k % 2 ? 1.5e-3 : 1.4e-3, 0.0));
    s.run(1000);  // 1 ms between commands
  }
  s.run(3000);  // the last ones take effect
  EXPECT_LE(s.shaker().drives().size(), 4u) << "the drive list grows with the commands";
  s.apply_drive(s.shaker().continued(s.time(), true, 25, 0.8e-3, 0.05));  // a ramp from 1.5 mm
  s.run(20000);  // mid-ramp
  std::stringstream checkpoint;
  s.save(checkpoint);
  expect_restored_run_continues_alike(s, c, checkpoint, 40000);
}

TEST(CheckpointTest, TruncatedOrForeignFileIsRefusedWithItsReason) {
  const RigConfig c = testing::bed_rig(1e-3, 0.1);
  DemSystem s(c);
  build_settled_bed(s, c);
  std::stringstream full;
  s.save(full);
  const std::string text = full.str();
  std::stringstream cut(text.substr(0, text.size() / 2));
  DemSystem a(c);
  try {
    a.restore(cut);
    FAIL() << "a checkpoint cut in half was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint:"), std::string::npos) << e.what();
  }
  std::stringstream foreign("bed: 1\n");
  EXPECT_THROW(a.restore(foreign), std::runtime_error);
}

TEST(CheckpointTest, ACheckpointDueInsideAPlanIsWrittenAtThePlansEnd) {
  // every 4 steps; the block stepper's plans under way after steps 3–6 and 11–13: the one due at 4 waits
  // for step 7, the one at 8 is written at once, the one at 12 waits for 14; none is dropped or doubled
  CheckpointClock clock(4);
  std::vector<std::uint64_t> saved;
  for (std::uint64_t step = 1; step <= 15; ++step) {
    const bool mid_plan = (step >= 3 && step <= 6) || (step >= 11 && step <= 13);
    if (clock.save_now(step, mid_plan)) saved.push_back(step);
  }
  EXPECT_EQ(saved, (std::vector<std::uint64_t>{7, 8, 14}));

  CheckpointClock never(0);  // no periodic checkpoints
  for (std::uint64_t step = 1; step <= 15; ++step) EXPECT_FALSE(never.save_now(step, false));
}

}  // namespace
}  // namespace tribo
