// Bed generation and settling (docs/model.md §8): beads placed at random without overlap in the cylinder
// (seeded), then left to fall and settle with the shaker off.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "core/config.h"
#include "core/dem.h"

namespace tribo {

// splitmix64 → uniform doubles: the same numbers from a seed on any platform and standard library.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return (next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal();  // standard normal (Box–Muller)

 private:
  std::uint64_t state_;
};

// Adds config.bead_count() beads at random, non-overlapping, in the cylinder above the plate.
void place_beads(DemSystem& system, const RigConfig& config);

struct SettleReport {
  bool settled = false;
  double duration = 0;   // s of sim time spent settling
  double rms_speed = 0;  // m/s at the end
  std::uint64_t steps = 0;
};

// Runs the bed with the shaker off until the RMS bead speed is below config.settle_speed (after the
// beads had time to fall, with a viscous quench from then on), or config.settle_time_max. `progress(sim_time)` is called now and then.
SettleReport settle(DemSystem& system, const RigConfig& config,
                    const std::function<void(double)>& progress = nullptr);

// Builds, settles and starts the drive of config at t = 0: the state shaking starts from.
SettleReport build_settled_bed(DemSystem& system, const RigConfig& config,
                               const std::function<void(double)>& progress = nullptr);

struct HeightStats {
  double mean = 0;  // m, mean bead-centre height above the plate's mean position
  double p95 = 0;   // m, 95th percentile
  double max = 0;   // m
};
// `scratch` avoids an allocation per call.
HeightStats bead_heights(const Beads& beads, std::vector<double>& scratch);

// Largest overlap between any two beads or a bead and a wall, m (for checks; O(N) via the list).
double max_overlap(const DemSystem& system);

}  // namespace tribo
