// DemSystem::save / restore: the checkpoint format. Plain text, one "name count" line per record and
// its values with 17 significant digits (exact for doubles), so that a checkpoint is readable, diffable
// and round-trips bit for bit.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>

#include "core/dem.h"

namespace tribo {
namespace {

// Version 2 dropped a never-written per-pair "charge moved" value; version 3 keeps each drive's start
// amplitude (the drives before the one in force are forgotten, so the motion cannot be rebuilt from rest).
// Versions 1 and 2 still load.
constexpr const char* kMagic = "tribo_rig_checkpoint 3";
constexpr const char* kMagicVersion2 = "tribo_rig_checkpoint 2";
constexpr const char* kMagicVersion1 = "tribo_rig_checkpoint 1";

void put(std::ostream& out, const char* name, const double* v, std::size_t n) {
  out << name << ' ' << n << '\n';
  char buf[32];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%.17g", v[i]);
    out << buf << (i + 1 == n || i % 8 == 7 ? '\n' : ' ');
  }
}
void put(std::ostream& out, const char* name, const std::vector<double>& v) { put(out, name, v.data(), v.size()); }

std::vector<double> take(std::istream& in, const char* name, std::size_t expected = SIZE_MAX) {
  std::string got;
  std::size_t n = 0;
  if (!(in >> got >> n) || got != name)
    throw std::runtime_error(std::string("checkpoint: expected record '") + name + "', found '" + got + "'");
  if (expected != SIZE_MAX && n != expected)
    throw std::runtime_error(std::string("checkpoint: record '") + name + "' has " + std::to_string(n) +
                             " values, expected " + std::to_string(expected));
  // no record of a bed holds more (10⁷ beads × 7 per contact): a larger count is a damaged file, refused
  // before anything is allocated for it
  if (n > 100000000)
    throw std::runtime_error(std::string("checkpoint: record '") + name + "' claims " + std::to_string(n) + " values");
  std::vector<double> v;
  v.reserve(std::min<std::size_t>(n, 1 << 20));
  for (std::size_t k = 0; k < n; ++k) {
    std::string word;
    if (!(in >> word)) throw std::runtime_error(std::string("checkpoint: record '") + name + "' is cut short");
    try {
      v.push_back(std::stod(word));  // reads "inf", "nan" and hex floats too
    } catch (const std::exception&) {  // not a number, or beyond a double's range
      throw std::runtime_error(std::string("checkpoint: record '") + name + "' holds '" + word + "', not a number");
    }
  }
  return v;
}

}  // namespace

void DemSystem::save(std::ostream& out) const {
  sync_view();  // (a save between plans, !mid_plan(), resumes bit for bit)
  out << kMagic << '\n';
  const double header[3] = {time_, static_cast<double>(steps_), static_cast<double>(beads_.size())};
  put(out, "time_steps_beads", header, 3);
  const Beads& b = beads_;
  put(out, "x", b.x); put(out, "y", b.y); put(out, "z", b.z);
  put(out, "vx", b.vx); put(out, "vy", b.vy); put(out, "vz", b.vz);
  put(out, "wx", b.wx); put(out, "wy", b.wy); put(out, "wz", b.wz);
  put(out, "radius", b.radius); put(out, "charge", b.charge);
  // the forces of the last step (velocity Verlet's next half-kick uses them); a flying bead's are those
  // of now, not its flight's start, for the restored run's first plan to start from
  std::vector<double> fx = b.fx, fy = b.fy, fz = b.fz;
  flying_forces_of_now(fx, fy, fz);
  put(out, "fx", fx); put(out, "fy", fy); put(out, "fz", fz);
  put(out, "tx", b.tx); put(out, "ty", b.ty); put(out, "tz", b.tz);
  put(out, "built_x", neighbours_.built_x()); put(out, "built_y", neighbours_.built_y());
  put(out, "built_z", neighbours_.built_z());
  put(out, "wall_charge", exchange_.wall_charge(), kWallCount);
  put(out, "wall_charge_error", exchange_.wall_charge_compensation(), kWallCount);
  const CollisionCounters& collisions = exchange_.counters();
  std::vector<double> counters;
  for (int t = 0; t < kContactTypes; ++t)
    counters.insert(counters.end(), {static_cast<double>(collisions.count[t]), collisions.impact_speed_sum[t],
                                     collisions.transferred[t], collisions.relaxed[t]});
  put(out, "collisions", counters);
  for (int w = 0; w < kWallCount; ++w) {
    put(out, "wall_xi_x", wall_slots_.xi_x[w]); put(out, "wall_xi_y", wall_slots_.xi_y[w]);
    put(out, "wall_xi_z", wall_slots_.xi_z[w]); put(out, "wall_area", wall_slots_.contact_area[w]);
  }
  // pair contact history: i, j, ξ, S, for the pairs in contact
  std::vector<double> pairs;
  const PairSlots& s = neighbours_.slots;
  for (std::size_t k = 0; k < neighbours_.pair_count(); ++k) {
    if (s.contact_area[k] == 0 && s.xi_x[k] == 0 && s.xi_y[k] == 0 && s.xi_z[k] == 0) continue;
    pairs.insert(pairs.end(), {static_cast<double>(neighbours_.owner[k]), static_cast<double>(neighbours_.neighbour[k]),
                               s.xi_x[k], s.xi_y[k], s.xi_z[k], s.contact_area[k]});
  }
  put(out, "pair_contacts", pairs);
  std::vector<double> drives;
  for (const ShakerMotion::Applied& a : shaker_.applied()) {
    const ShakerDrive& d = a.drive;
    drives.insert(drives.end(),
                  {d.t0, d.enabled ? 1.0 : 0.0, d.frequency, d.amplitude, d.phase, d.ramp_duration, a.start_amplitude});
  }
  put(out, "drives", drives);
  out << "end\n";
  if (!out) throw std::runtime_error("checkpoint: write failed");
}

void DemSystem::restore(std::istream& in) {
  end_flights();
  std::string line;
  std::getline(in, line);
  if (line != kMagic && line != kMagicVersion2 && line != kMagicVersion1)
    throw std::runtime_error("checkpoint: not a tribo_rig checkpoint (first line '" + line + "')");
  const std::size_t per_drive = line == kMagic ? 7 : 6;  // t0, enabled, ν, A, phase, ramp (version 3: A at t0)
  const std::size_t per_pair = line == kMagicVersion1 ? 7 : 6;  // i, j, ξ, S (version 1: and a zero)
  const std::vector<double> header = take(in, "time_steps_beads", 3);
  // whole, finite counts, or the casts below would be undefined
  if (!std::isfinite(header[0]) || !(header[1] >= 0 && header[1] < 1e18 && header[1] == std::floor(header[1])) ||
      !(header[2] >= 0 && header[2] <= 1e7 && header[2] == std::floor(header[2])))
    throw std::runtime_error("checkpoint: record 'time_steps_beads' is not a time, a step count and a bead count");
  const std::size_t n = static_cast<std::size_t>(header[2]);
  std::vector<double> x = take(in, "x", n), y = take(in, "y", n), z = take(in, "z", n);
  std::vector<double> vx = take(in, "vx", n), vy = take(in, "vy", n), vz = take(in, "vz", n);
  std::vector<double> wx = take(in, "wx", n), wy = take(in, "wy", n), wz = take(in, "wz", n);
  std::vector<double> radius = take(in, "radius", n), charge = take(in, "charge", n);
  std::vector<double> fx = take(in, "fx", n), fy = take(in, "fy", n), fz = take(in, "fz", n);
  std::vector<double> tx = take(in, "tx", n), ty = take(in, "ty", n), tz = take(in, "tz", n);
  std::vector<double> bx = take(in, "built_x", n), by = take(in, "built_y", n), bz = take(in, "built_z", n);
  const std::vector<double> walls = take(in, "wall_charge", kWallCount);
  const std::vector<double> wall_errors = take(in, "wall_charge_error", kWallCount);
  const std::vector<double> counters = take(in, "collisions", 4 * kContactTypes);
  WallSlots wall_slots;
  wall_slots.resize(n);
  for (int w = 0; w < kWallCount; ++w) {
    wall_slots.xi_x[w] = take(in, "wall_xi_x", n); wall_slots.xi_y[w] = take(in, "wall_xi_y", n);
    wall_slots.xi_z[w] = take(in, "wall_xi_z", n); wall_slots.contact_area[w] = take(in, "wall_area", n);
  }
  const std::vector<double> pairs = take(in, "pair_contacts");
  const std::vector<double> drives = take(in, "drives");
  std::string end;
  if (!(in >> end) || end != "end") throw std::runtime_error("checkpoint: missing 'end' (file cut short?)");
  if (pairs.size() % per_pair || drives.size() % per_drive) throw std::runtime_error("checkpoint: malformed contact or drive records");

  // what the state's arithmetic needs: finite positions, velocities and charges, positive radii, whole
  // indices and counts (a damaged file is refused here, before any cast or cell index is taken from it)
  for (std::size_t i = 0; i < n; ++i) {
    const double values[] = {x[i], y[i], z[i], vx[i], vy[i], vz[i], wx[i], wy[i], wz[i], charge[i], bx[i], by[i], bz[i]};
    for (double v : values)
      if (!std::isfinite(v)) throw std::runtime_error("checkpoint: bead " + std::to_string(i) + " has a non-finite value");
    if (!(radius[i] > 0 && radius[i] < 1))
      throw std::runtime_error("checkpoint: bead " + std::to_string(i) + " has a radius outside (0, 1) m");
  }
  auto whole = [](double v, double most) { return v >= 0 && v <= most && v == std::floor(v); };
  for (std::size_t p = 0; p + per_pair <= pairs.size(); p += per_pair)
    if (!whole(pairs[p], double(n) - 1) || !whole(pairs[p + 1], double(n) - 1))
      throw std::runtime_error("checkpoint: a pair contact names a bead that is not there");
  for (int t = 0; t < kContactTypes; ++t)
    if (!whole(counters[4 * t], 1e18)) throw std::runtime_error("checkpoint: a collision count is not a whole number");

  beads_ = Beads();
  max_radius_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    beads_.add(x[i], y[i], z[i], radius[i], bead_density_);
    max_radius_ = std::max(max_radius_, radius[i]);
    beads_.vx[i] = vx[i]; beads_.vy[i] = vy[i]; beads_.vz[i] = vz[i];
    beads_.wx[i] = wx[i]; beads_.wy[i] = wy[i]; beads_.wz[i] = wz[i];
    beads_.charge[i] = charge[i];
  }
  beads_.fx = fx; beads_.fy = fy; beads_.fz = fz;
  beads_.tx = tx; beads_.ty = ty; beads_.tz = tz;
  // the neighbour list as it was built (from the positions of its last build), then the history
  Beads built = beads_;
  built.x = bx; built.y = by; built.z = bz;
  neighbours_ = NeighbourList();
  neighbours_.configure(max_radius_, skin_, box_.radius);
  neighbours_.rebuild(built);
  lists_current_ = true;
  wall_slots_ = wall_slots;
  for (std::size_t p = 0; p < pairs.size(); p += per_pair) {
    const int i = static_cast<int>(pairs[p]), j = static_cast<int>(pairs[p + 1]);
    bool found = false;
    for (std::size_t k = 0; k < neighbours_.pair_count() && !found; ++k) {
      if (neighbours_.owner[k] != i || neighbours_.neighbour[k] != j) continue;
      PairSlots& s = neighbours_.slots;
      s.xi_x[k] = pairs[p + 2]; s.xi_y[k] = pairs[p + 3]; s.xi_z[k] = pairs[p + 4];
      s.contact_area[k] = pairs[p + 5];
      found = true;
    }
    if (!found) throw std::runtime_error("checkpoint: contact " + std::to_string(i) + "-" + std::to_string(j) +
                                         " is not a neighbour pair of the saved positions");
  }
  for (int w = 0; w < kWallCount; ++w) {
    exchange_.wall_charge_accounts()[w] = walls[w];
    exchange_.wall_charge_compensation()[w] = wall_errors[w];
  }
  CollisionCounters& restored = exchange_.counters();
  for (int t = 0; t < kContactTypes; ++t) {
    restored.count[t] = static_cast<std::uint64_t>(counters[4 * t]);
    restored.impact_speed_sum[t] = counters[4 * t + 1];
    restored.transferred[t] = counters[4 * t + 2];
    restored.relaxed[t] = counters[4 * t + 3];
  }
  try {
    if (per_drive == 7) {
      std::vector<ShakerMotion::Applied> applied;
      for (std::size_t d = 0; d < drives.size(); d += 7)
        applied.push_back({{drives[d], drives[d + 1] != 0, drives[d + 2], drives[d + 3], drives[d + 4], drives[d + 5]},
                           drives[d + 6]});
      shaker_ = ShakerMotion::restore(applied);
    } else {  // versions 1 and 2: every drive from rest, rebuilt by applying them
      shaker_ = ShakerMotion();
      for (std::size_t d = 0; d < drives.size(); d += 6)
        shaker_.apply({drives[d], drives[d + 1] != 0, drives[d + 2], drives[d + 3], drives[d + 4], drives[d + 5]});
    }
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("checkpoint: drives: ") + e.what());
  }
  steps_ = static_cast<std::uint64_t>(header[1]);
  field_.reset();
  set_time(header[0]);
  forces_current_ = true;  // the saved forces are those of the saved state
}

}  // namespace tribo
