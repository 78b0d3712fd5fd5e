#include "ros/rig_outputs.h"

#include <algorithm>
#include <cmath>

#include "ros/msg_conversion.h"

namespace tribo {

const char* const kParticleStatesTopic = "particles/states";
const char* const kShakerStateTopic = "shaker/state";
const char* const kBedChargeTopic = "bed/charge";
const char* const kCollisionStatsTopic = "collisions/stats";

std::uint64_t interval_steps(double rate, double dt) {
  if (rate <= 0) return 0;
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(1.0 / (rate * dt))));
}

RigOutputs::RigOutputs(const RigConfig& c, const DemSystem& system)
    : every_states_(interval_steps(c.particle_states_rate, c.time_step)),
      every_shaker_(interval_steps(c.shaker_state_rate, c.time_step)),
      every_charge_(interval_steps(c.bed_charge_rate, c.time_step)),
      every_stats_(interval_steps(c.collision_stats_rate, c.time_step)),
      gravity_(c.gravity),
      bed_mass_(c.bed_mass),
      window_(c.collision_window, every_stats_ ? every_stats_ * c.time_step : c.collision_window) {}

int RigOutputs::emit(std::uint64_t step, const DemSystem& system, OutputSink& sink) {
  int messages = 0;
  const double t = system.time();
  if (every_shaker_ && step % every_shaker_ == 0) {
    sink.shaker_state(to_msg(system.plate(), t, gravity_));
    ++messages;
  }
  if (every_charge_ && step % every_charge_ == 0) {
    sink.bed_charge(bed_charge_msg(system, bed_mass_));
    ++messages;
  }
  if (every_stats_ && step % every_stats_ == 0) {
    window_.sample(t, system.collisions());
    if (step > 0) {  // a window needs two snapshots
      sink.collision_stats(to_msg(window_.stats(), t));
      ++messages;
    }
  }
  if (every_states_ && step % every_states_ == 0) {
    to_msg(system.beads(), t, states_);
    sink.particle_states(states_);
    ++messages;
  }
  return messages;
}

}  // namespace tribo
