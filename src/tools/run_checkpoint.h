// A run's checkpoint (tribo_run --checkpoint-every, --resume; README "Faults and recovery"): the
// configuration the run was started with (the yaml texts and the overrides, so that resuming needs no
// other file), the run's progress, then the system's full state (DemSystem::save). Plain text.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/bed.h"
#include "core/config.h"
#include "core/dem.h"

namespace tribo {

struct RunProgress {
  std::uint64_t step = 0;         // vibration steps done (the outputs of this step are in the bags)
  int bags = 1;                   // bags written so far: run.bag, run_2.bag, …
  int beads = 0;
  SettleReport settle;
  HeightStats settled;            // the bed before shaking
  HeightStats height_sum;         // sums of the 1 ms height samples so far
  std::uint64_t height_samples = 0;
  std::uint64_t messages = 0;     // written to the bags
  double wall_seconds = 0;        // of vibration, all parts so far
  std::vector<double> window;     // the collision window's snapshots (CollisionWindow::save)
};

struct RunCheckpoint {
  std::string rig_yaml, charging_yaml;  // the texts the run's configuration was read from
  std::string rig_name, charging_name;  // where they came from, for messages
  std::vector<Override> overrides;
  RunProgress progress;
};

// The checkpoint text (header, then the system's state).
std::string run_checkpoint_text(const RunCheckpoint& run, const DemSystem& system);
// Reads the header into `run` and leaves the system's state text in `state`; throws std::runtime_error
// naming `name` and what is wrong.
RunCheckpoint parse_run_checkpoint(const std::string& text, const std::string& name, std::string& state);

}  // namespace tribo
