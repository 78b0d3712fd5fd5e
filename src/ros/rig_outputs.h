// What the simulated rig emits, at the configured rates of sim time: particles/states, shaker/state,
// bed/charge, collisions/stats. The headless runner writes them to a bag, the simulator node publishes
// them: both through this one class, so that the two give the same topics and messages.
#pragma once

#include <cstdint>

#include <tribo_rig/BedCharge.h>
#include <tribo_rig/CollisionStats.h>
#include <tribo_rig/ParticleStates.h>
#include <tribo_rig/ShakerState.h>

#include "core/collision_window.h"
#include "core/config.h"
#include "core/dem.h"

namespace tribo {

// Topic names (relative, docs/rig.md)
extern const char* const kParticleStatesTopic;  // "particles/states"
extern const char* const kShakerStateTopic;     // "shaker/state"
extern const char* const kBedChargeTopic;       // "bed/charge"
extern const char* const kCollisionStatsTopic;  // "collisions/stats"

// Steps between outputs at `rate` Hz of sim time with a step of dt s (0: never).
std::uint64_t interval_steps(double rate, double dt);

class OutputSink {
 public:
  virtual ~OutputSink() = default;
  virtual void particle_states(const tribo_rig::ParticleStates& msg) = 0;
  virtual void shaker_state(const tribo_rig::ShakerState& msg) = 0;
  virtual void bed_charge(const tribo_rig::BedCharge& msg) = 0;
  virtual void collision_stats(const tribo_rig::CollisionStats& msg) = 0;
};

class RigOutputs {
 public:
  RigOutputs(const RigConfig& config, const DemSystem& system);
  // Emits what is due at `step` (steps since t = 0, the step the system has just completed; 0 before
  // the first). Returns the number of messages emitted.
  int emit(std::uint64_t step, const DemSystem& system, OutputSink& sink);
  // Start again at t = 0 (after a reset of the run).
  void restart() { window_.clear(); }
  // kg, the bed's mass m_b (bed.mass): what a lab weighs into the cup, the one mass every specific charge
  // of a simulated run divides by (not N m_p of the round(m_b / m_p) beads, 0.995 g for 1 g)
  double bed_mass() const { return bed_mass_; }
  // the collision window's snapshots, for a run's checkpoint
  CollisionWindow& window() { return window_; }

 private:
  std::uint64_t every_states_, every_shaker_, every_charge_, every_stats_;  // steps; 0 = never
  double gravity_, bed_mass_;
  CollisionWindow window_;
  tribo_rig::ParticleStates states_;  // reused: its arrays keep their size
};

}  // namespace tribo
