#include "tools/experiment.h"

#include <rosbag/bag.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "core/checkpoint_file.h"
#include "ros/msg_conversion.h"
#include "ros/rig_outputs.h"

namespace tribo {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The rig's outputs into a bag, stamped in sim time.
class BagSink : public OutputSink {
 public:
  explicit BagSink(rosbag::Bag& bag) : bag_(bag) {}
  void particle_states(const tribo_rig::ParticleStates& m) override { write(kParticleStatesTopic, m); }
  void shaker_state(const tribo_rig::ShakerState& m) override { write(kShakerStateTopic, m); }
  void bed_charge(const tribo_rig::BedCharge& m) override { write(kBedChargeTopic, m); }
  void collision_stats(const tribo_rig::CollisionStats& m) override { write(kCollisionStatsTopic, m); }

 private:
  template <class M>
  void write(const char* topic, const M& m) {
    bag_.write(topic, std::max(m.header.stamp, ros::TIME_MIN), m);
  }
  rosbag::Bag& bag_;
};

}  // namespace

RunResult run_experiment(const RunOptions& options) {
  const RigConfig& config = options.config;
  RunResult result;
  DemSystem system(config);

  Clock::time_point last_settle_progress = Clock::now();  // per run, not shared between runs
  auto settle_progress = [&](double t) {
    if (!options.progress) return;
    if (seconds_since(last_settle_progress) < 2.0) return;
    last_settle_progress = Clock::now();
    std::fprintf(stderr, "[tribo_run] settling: %.3f s of sim time, RMS speed %.2e m/s\n", t,
                 system.rms_speed());
  };
  std::vector<double> scratch;
  RunProgress progress = options.checkpoint.progress;
  const bool resuming = !options.resume_state.empty();
  if (resuming) {
    std::istringstream state(options.resume_state);
    system.restore(state);  // throws on a malformed state, with its reason
    result.settle = progress.settle;
    result.settled = progress.settled;
    result.beads = progress.beads;
    result.resumed = true;
    if (result.beads != static_cast<int>(system.beads().size()))
      throw std::runtime_error("the checkpoint's progress names " + std::to_string(result.beads) + " beads, its state " +
                               std::to_string(system.beads().size()));
    if (options.progress)
      std::fprintf(stderr, "[tribo_run] resumed at t = %.3f / %.3f s (%d beads), into bag %d of the run\n",
                   system.time(), config.duration, result.beads, progress.bags + 1);
    progress.bags += 1;
  } else {
    result.settle = build_settled_bed(system, config, settle_progress);
    result.beads = static_cast<int>(system.beads().size());
    result.settled = bead_heights(system.beads(), scratch);
    progress = RunProgress();
    progress.beads = result.beads;
    progress.settle = result.settle;
    progress.settled = result.settled;
    if (options.progress)
      std::fprintf(stderr, "[tribo_run] %d beads %s after %.3f s (RMS speed %.2e m/s); vibrating for %.3f s\n",
                   result.beads, result.settle.settled ? "settled" : "did NOT settle", result.settle.duration,
                   result.settle.rms_speed, config.duration);
  }
  result.bags = progress.bags;

  rosbag::Bag bag;
  const bool record = !options.bag_path.empty();
  if (record) {
    bag.open(options.bag_path, rosbag::bagmode::Write);
    if (config.compress_lz4) bag.setCompression(rosbag::compression::LZ4);
  }
  const double dt = config.time_step;
  const std::uint64_t total = static_cast<std::uint64_t>(std::llround(config.duration / dt));
  const std::uint64_t every_height = interval_steps(1000.0, dt);
  RigOutputs outputs(config, system);
  const double bed_mass = outputs.bed_mass();
  BagSink sink(bag);
  auto write_outputs = [&](std::uint64_t step) {
    if (record) result.messages += outputs.emit(step, system, sink);
  };

  HeightStats sum = progress.height_sum;
  std::uint64_t samples = progress.height_samples;
  result.messages = progress.messages;
  if (resuming) outputs.window().restore(progress.window);
  const std::uint64_t every_checkpoint =
      options.checkpoint_path.empty() || options.checkpoint_every <= 0
          ? 0
          : std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(options.checkpoint_every / dt)));
  const Clock::time_point start = Clock::now();
  // the run so far (outputs of `done` steps in the bags) as a run checkpoint: the one before stays
  auto save_checkpoint = [&](std::uint64_t done) {
    RunCheckpoint c = options.checkpoint;
    c.progress = progress;
    c.progress.step = done;
    c.progress.height_sum = sum;
    c.progress.height_samples = samples;
    c.progress.messages = result.messages;
    c.progress.wall_seconds = progress.wall_seconds + seconds_since(start);
    c.progress.window = outputs.window().save();
    // a run killed after this checkpoint leaves later messages in this bag too: the analysis joining
    // the bags keeps each bag only up to where the next one begins
    write_file_atomically(options.checkpoint_path, run_checkpoint_text(c, system), true);
    result.checkpoint = options.checkpoint_path;
  };
  Clock::time_point last_progress = start;
  if (!resuming) write_outputs(0);
  GuardedStepper stepper(system, options.limits);  // stops the run at a NaN, an escape, a deep overlap
  std::uint64_t step = progress.step;
  // The periodic checkpoints fall between the block stepper's plans (CheckpointClock), and with checkpoints
  // on an interrupted run steps to its plan's end before it stops: the runs resumed from either are the
  // uninterrupted one bit for bit.
  CheckpointClock checkpoint_clock(every_checkpoint);
  for (; step < total; ++step) {
    if (options.stop && options.stop->load(std::memory_order_relaxed) && !(every_checkpoint && system.mid_plan())) {
      result.interrupted = true;
      if (every_checkpoint) save_checkpoint(step);  // the state whose outputs are all in the bag
      break;
    }
    if (step + 1 == options.inject_nan_step && options.inject_nan_bead < result.beads)
      system.beads().vx[options.inject_nan_bead] = std::nan("");
    if (const std::optional<StepFault> fault = stepper.step()) {
      result.interrupted = true;
      result.fault = fault->message();
      for (char& c : result.fault)
        if (c == '"') c = '\'';  // it goes into the summary as a double-quoted YAML string
      if (!options.fault_checkpoint.empty()) {
        try {
          stepper.write_state_before_fault(options.fault_checkpoint);
          result.fault_checkpoint = options.fault_checkpoint;
        } catch (const std::runtime_error& e) {
          result.fault += std::string("; ") + e.what();
        }
      }
      ++step;
      write_outputs(step);  // the faulty state is recorded too: the bag shows what went wrong
      break;
    }
    write_outputs(step + 1);
    if ((step + 1) % every_height == 0) {
      // (the const view: a look ends no flight, where the mutable one would end the plan here)
      const HeightStats h = bead_heights(std::as_const(system).beads(), scratch);
      sum.mean += h.mean;
      sum.p95 += h.p95;
      sum.max += h.max;
      ++samples;
    }
    if (checkpoint_clock.save_now(step + 1, system.mid_plan()) && step + 1 < total) save_checkpoint(step + 1);
    if (options.progress && (step & 1023) == 0 && seconds_since(last_progress) >= 2.0) {
      last_progress = Clock::now();
      const double wall = seconds_since(start), t = system.time();
      const double rtf = t / wall;
      // 1 nC/g = 1e-6 C/kg
      std::fprintf(stderr, "[tribo_run] t = %.3f / %.3f s   real-time factor %.3f   ETA %.0f s   Q = %.3f nC/g\n", t,
                   config.duration, rtf, (config.duration - t) / rtf, 1e6 * system.bead_charge() / bed_mass);
    }
  }
  result.steps = step - progress.step;
  result.specific_charge = system.bead_charge() / bed_mass;
  result.wall_seconds = seconds_since(start);
  result.vibrated = system.time();
  if (samples) {
    result.vibrating.mean = sum.mean / samples;
    result.vibrating.p95 = sum.p95 / samples;
    result.vibrating.max = sum.max / samples;
  }
  if (result.steps && result.beads)
    result.ns_per_particle_step = 1e9 * result.wall_seconds / (double(result.steps) * result.beads);
  if (result.wall_seconds > 0) result.real_time_factor = result.vibrated / result.wall_seconds;
  if (record) bag.close();
  return result;
}

std::string summary_yaml(const RunOptions& o, const RunResult& r) {
  const RigConfig& c = o.config;
  std::ostringstream s;
  s.precision(6);
  s << "# tribo_run summary (SI units; heights are bead-centre heights above the plate's mean position)\n"
    << "config: \"" << c.source << "\"\n"
    << "bag: \"" << o.bag_path << "\"\n"
    << "bed_mass: " << c.bed_mass << "          # kg\n"
    << "beads: " << r.beads << "\n"
    << "seed: " << c.seed << "\n"
    << "frequency: " << c.drive.frequency << "          # Hz\n"
    << "amplitude: " << c.drive.amplitude << "          # m\n"
    << "time_step: " << c.time_step << "          # s\n"
    << "settled: " << (r.settle.settled ? "true" : "false") << "\n"
    << "settle_time: " << r.settle.duration << "          # s of sim time\n"
    << "settled_height_mean: " << r.settled.mean << "          # m\n"
    << "settled_height_p95: " << r.settled.p95 << "          # m (H0)\n"
    << "duration_requested: " << c.duration << "          # s\n"
    << "duration_vibrated: " << r.vibrated << "          # s\n"
    << "interrupted: " << (r.interrupted ? "true" : "false") << "\n"
    << "resumed: " << (r.resumed ? "true" : "false") << "          # from a checkpoint (--resume)\n"
    << "bags: " << r.bags << "          # run.bag, run_2.bag, ... in time order\n"
    << "checkpoint: \"" << r.checkpoint << "\"\n"
    << "fault: \"" << r.fault << "\"\n"
    << "fault_checkpoint: \"" << r.fault_checkpoint << "\"\n"
    << "height_mean: " << r.vibrating.mean << "          # m, time average\n"
    << "height_p95: " << r.vibrating.p95 << "          # m, time average of the 95th percentile\n"
    << "height_max: " << r.vibrating.max << "          # m, time average of the maximum\n"
    << "delta_height_p95: " << r.vibrating.p95 - r.settled.p95 << "          # m, H - H0\n"
    << "charging: " << (c.charging.enabled ? "true" : "false") << "\n"
    << "specific_charge_final: " << r.specific_charge << "          # C/kg (x 1e6 = nC/g)\n"
    << "wall_time: " << r.wall_seconds << "          # s, vibration only\n"
    << "ns_per_particle_step: " << r.ns_per_particle_step << "\n"
    << "real_time_factor: " << r.real_time_factor << "\n"
    << "bag_messages: " << r.messages << "\n";
  return s.str();
}

}  // namespace tribo
