// The headless experiment: build and settle a bed, vibrate it, write the rig topics to a bag. The
// runner, the tests and the benchmarks share it; the ROS simulator node composes the same core.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "core/bed.h"
#include "core/config.h"
#include "core/step_guard.h"
#include "tools/run_checkpoint.h"

namespace tribo {

struct RunOptions {
  RigConfig config;
  std::string bag_path;        // empty: no bag
  bool progress = true;        // progress lines on stderr
  const std::atomic<bool>* stop = nullptr;  // set (e.g. by SIGINT) to end the run early, cleanly
  std::string fault_checkpoint;  // where the state just before a guard's fault goes (empty: nowhere)
  // Periodic checkpoints of the run (README "Faults and recovery"): every `checkpoint_every` s of sim time
  // (0: none) and when a signal ends the run, to `checkpoint_path` (the one before kept as .previous).
  // `checkpoint` carries the configuration's texts; its progress is filled in at each checkpoint.
  std::string checkpoint_path;
  double checkpoint_every = 0;
  RunCheckpoint checkpoint;
  // Resuming: the state text of a run checkpoint (empty: a new run from a fresh bed) and its progress.
  std::string resume_state;
  StepLimits limits;             // the step guards' bounds
  // A test of the guards: before vibration step `inject_nan_step` (1-based; 0: never), bead
  // `inject_nan_bead`'s vx becomes NaN.
  std::uint64_t inject_nan_step = 0;
  int inject_nan_bead = 0;
};

struct RunResult {
  int beads = 0;
  SettleReport settle;
  HeightStats settled;          // the bed before shaking (H0 = settled.p95)
  HeightStats vibrating;        // time averages over the vibration, sampled every 1 ms
  double vibrated = 0;          // s of sim time actually vibrated
  bool interrupted = false;
  std::string fault;            // a guard's diagnostic when it stopped the run (empty: none)
  std::string fault_checkpoint; // the checkpoint of the state just before the fault, if written
  std::string checkpoint;       // the last run checkpoint written (empty: none)
  int bags = 1;                 // the bags of the whole run so far, this one included
  bool resumed = false;
  std::uint64_t steps = 0;      // vibration steps
  double wall_seconds = 0;      // of the vibration alone
  double ns_per_particle_step = 0;
  double real_time_factor = 0;  // sim seconds per wall second
  std::uint64_t messages = 0;   // written to the bag
  double specific_charge = 0;   // C/kg, Σq / bed mass at the end
};

RunResult run_experiment(const RunOptions& options);

// A short YAML summary of a run (units in the keys' comments).
std::string summary_yaml(const RunOptions& options, const RunResult& result);

}  // namespace tribo
