// A checkpoint on disk, written so that a crash at any moment leaves a whole one: the new state goes to a
// temporary file beside the target, is flushed to the disk (fsync), and only then renamed over the old one.
#pragma once

#include <cstdint>
#include <string>

#include "core/dem.h"

namespace tribo {

// Writes `data` to `path` atomically. With keep_previous, the file it replaces stays as path + ".previous"
// until the new one is whole (a crash between the two renames leaves both the old and the new whole).
// Throws std::runtime_error naming the path and the cause.
void write_file_atomically(const std::string& path, const std::string& data, bool keep_previous = false);

// Writes system.save() to `path` atomically.
void write_checkpoint(const DemSystem& system, const std::string& path);

// Restores `system` from the checkpoint at `path`; throws std::runtime_error naming the path.
void read_checkpoint(DemSystem& system, const std::string& path);

// When a run's periodic checkpoint is written: every `every_steps` steps (0: never), and on the block
// stepper, when one falls due inside a plan, at that plan's end (at most integration.block_steps later), so
// that the run resumed from it is the uninterrupted one bit for bit (a save inside a plan restores to
// rounding only). Two that fall due inside one plan (every_steps below block_steps) make one save. tribo_run
// and the simulator node ask it after every step.
class CheckpointClock {
 public:
  explicit CheckpointClock(std::uint64_t every_steps) : every_steps_(every_steps) {}
  // after the step that brought the run to `step` steps: whether to write the checkpoint now
  bool save_now(std::uint64_t step, bool mid_plan) {
    due_ = due_ || (every_steps_ != 0 && step % every_steps_ == 0);
    if (!due_ || mid_plan) return false;
    due_ = false;
    return true;
  }

 private:
  std::uint64_t every_steps_;
  bool due_ = false;  // one fell due and waits for the plan's end
};

}  // namespace tribo
