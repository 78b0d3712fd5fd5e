#include "core/bed.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

namespace tribo {

double Random::normal() {
  double u1 = uniform();
  while (u1 <= 0) u1 = uniform();
  const double u2 = uniform();
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
}

void place_beads(DemSystem& system, const RigConfig& config) {
  const int n = config.bead_count();
  const double radius = config.bead_radius();
  const double gap = 1e-3 * radius;                     // keeps placed beads clear of walls and each other
  const double reach = config.box_radius - radius - gap;  // m, largest radial position of a centre
  // a loose column (solid fraction ~0.2) that the beads then fall out of
  const double bead_volume = sphere_volume(radius);
  double column = n * bead_volume / (0.2 * M_PI * reach * reach) + 2 * radius;
  if (config.lid_enabled) column = std::min(column, config.lid_height - 2 * radius - gap);
  Random rng(config.seed);

  // hash grid of cell 2R: a new bead can only overlap beads in the 27 cells around it
  const double cell = 2 * radius + gap;
  auto key = [&](double x, double y, double z) {
    const long ix = std::lround(std::floor(x / cell)) + 1000, iy = std::lround(std::floor(y / cell)) + 1000;
    const long iz = std::lround(std::floor(z / cell));
    return (iz * 4096 + iy) * 4096 + ix;
  };
  std::unordered_map<long, std::vector<int>> grid;
  std::vector<double> px, py, pz;
  const double min_d2 = (2 * radius + gap) * (2 * radius + gap);
  int attempts = 0;
  while (static_cast<int>(px.size()) < n) {
    const double r = reach * std::sqrt(rng.uniform()), a = 2 * M_PI * rng.uniform();
    const double x = r * std::cos(a), y = r * std::sin(a);
    const double z = radius + gap + column * rng.uniform();
    bool free = true;
    for (int dz = -1; dz <= 1 && free; ++dz)
      for (int dy = -1; dy <= 1 && free; ++dy)
        for (int dx = -1; dx <= 1 && free; ++dx) {
          auto it = grid.find(key(x + dx * cell, y + dy * cell, z + dz * cell));
          if (it == grid.end()) continue;
          for (int j : it->second) {
            const double ex = px[j] - x, ey = py[j] - y, ez = pz[j] - z;
            if (ex * ex + ey * ey + ez * ez < min_d2) { free = false; break; }
          }
        }
    if (!free) {
      if (++attempts > 2000) {  // crowded: make the column taller rather than loop for ever
        if (config.lid_enabled)
          throw std::runtime_error("bed.mass = " + std::to_string(config.bed_mass) + " kg (" + std::to_string(n) +
                                   " beads) does not fit below the lid at box.lid.height = " +
                                   std::to_string(config.lid_height) + " m; allowed: a higher lid or a lighter bed");
        column *= 1.2;
        attempts = 0;
      }
      continue;
    }
    attempts = 0;
    grid[key(x, y, z)].push_back(static_cast<int>(px.size()));
    px.push_back(x); py.push_back(y); pz.push_back(z);
  }
  for (int i = 0; i < n; ++i) system.add_bead(px[i], py[i], pz[i], radius);
  system.reset_contacts();
}

SettleReport settle(DemSystem& system, const RigConfig& config,
                    const std::function<void(double)>& progress) {
  SettleReport report;
  const Beads& b = system.beads();
  const double top = b.size() ? *std::max_element(b.z.begin(), b.z.end()) : 0;
  // the highest bead must at least have had time to land
  const double fall_time = config.gravity > 0 ? std::sqrt(2 * std::max(top, 0.0) / config.gravity) : 0;
  const double t_start = system.time();
  const std::uint64_t chunk = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(1e-3 / system.time_step()));
  int quiet_ms = 0;
  while (true) {
    system.run(chunk);
    Beads& beads = system.beads();  // after the steps (the block stepper brings its flights to now)
    // Without rolling resistance a bead rolling on the plate never stops: once the beads have had
    // time to land, settling (preparation only, never the measured run) damps all motion with a
    // 10 ms time constant.
    if (system.time() - t_start > fall_time) {
      const double keep = std::exp(-static_cast<double>(chunk) * system.time_step() / 0.01);
      for (auto* v : {&beads.vx, &beads.vy, &beads.vz, &beads.wx, &beads.wy, &beads.wz})
        for (double& c : *v) c *= keep;
    }
    report.steps += chunk;
    report.duration = system.time() - t_start;
    report.rms_speed = system.rms_speed();
    // slow for 10 ms on end, not for an instant: a bead at the top of a bounce is slow too
    quiet_ms = (report.duration > fall_time && report.rms_speed < config.settle_speed) ? quiet_ms + 1 : 0;
    if (quiet_ms >= 10) {
      report.settled = true;
      break;
    }
    if (report.duration >= config.settle_time_max) break;
    if (progress) progress(report.duration);
  }
  return report;
}

SettleReport build_settled_bed(DemSystem& system, const RigConfig& config,
                               const std::function<void(double)>& progress) {
  place_beads(system, config);
  const bool charging = system.charging_enabled();
  system.set_charging(false);  // charges start at q0 when shaking starts (docs/model.md §8)
  const SettleReport report = settle(system, config, progress);
  system.set_charging(charging);
  system.reset_charges(config.charging.initial_charge);
  ShakerDrive drive = config.drive;
  drive.t0 = 0;
  ShakerMotion motion;
  motion.apply(drive);
  system.set_shaker(motion);
  // the bed settled on the plate at rest (z = 0); it starts where the drive puts the plate at t = 0
  const double start = system.shaker().at(0).displacement;
  Beads& beads = system.beads();
  for (double& z : beads.z) z += start;
  // and at rest, as a bed poured into the cup is: the quench leaves speeds below settle_speed, not zero,
  // and such random millimetre-per-second speeds desynchronise the beads' bounces from the first cycle
  for (auto* v : {&beads.vx, &beads.vy, &beads.vz, &beads.wx, &beads.wy, &beads.wz})
    std::fill(v->begin(), v->end(), 0.0);
  system.set_time(0);
  return report;
}

HeightStats bead_heights(const Beads& beads, std::vector<double>& scratch) {
  HeightStats h;
  const std::size_t n = beads.size();
  if (n == 0) return h;
  scratch.assign(beads.z.begin(), beads.z.end());
  double sum = 0;
  for (double z : scratch) sum += z;
  h.mean = sum / n;
  const std::size_t k = std::min(n - 1, static_cast<std::size_t>(std::ceil(0.95 * n)) - 1);
  std::nth_element(scratch.begin(), scratch.begin() + k, scratch.end());
  h.p95 = scratch[k];
  h.max = *std::max_element(beads.z.begin(), beads.z.end());
  return h;
}

double max_overlap(const DemSystem& s) {
  const Beads& b = s.beads();
  const NeighbourList& nl = s.neighbours();
  double worst = 0;
  for (std::size_t i = 0; i + 1 < nl.first.size(); ++i)
    for (int k = nl.first[i]; k < nl.first[i + 1]; ++k) {
      const int j = nl.neighbour[k];
      const double d = std::sqrt((b.x[j] - b.x[i]) * (b.x[j] - b.x[i]) + (b.y[j] - b.y[i]) * (b.y[j] - b.y[i]) +
                                 (b.z[j] - b.z[i]) * (b.z[j] - b.z[i]));
      worst = std::max(worst, b.radius[i] + b.radius[j] - d);
    }
  const double zp = s.plate().displacement;
  for (std::size_t i = 0; i < b.size(); ++i) {
    worst = std::max(worst, b.radius[i] - (b.z[i] - zp));
    worst = std::max(worst, std::hypot(b.x[i], b.y[i]) + b.radius[i] - s.box().radius);
  }
  return worst;
}

}  // namespace tribo
