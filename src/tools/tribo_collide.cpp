// tribo_collide: a few beads from a given state, no settling: the per-collision comparison with
// LAMMPS (scripts/collisions). The state comes in as a LAMMPS data file (atom_style sphere), so both
// codes read the same file; the beads' states go out as "step id x y z vx vy vz wx wy wz" lines.
// Rig frame and SI units throughout: z above the plate's mean position, m, m/s, rad/s.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <utility>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/dem.h"
#include "core/lammps_data.h"
#include "tools/cli.h"

namespace {

const char* kUsage =
    "usage: tribo_collide --data FILE --steps N [--every K] [--config rig.yaml] [--set KEY=VALUE]...\n"
    "       tribo_collide --constants [--config rig.yaml] [--set KEY=VALUE]...\n"
    "  --data FILE   beads as a LAMMPS data file (atom_style sphere; Atoms: id type diameter density x y z,\n"
    "                Velocities: id vx vy vz wx wy wz), rig frame, SI units\n"
    "  --steps N     steps of integration.time_step to run (the drive is the configuration's shaker)\n"
    "  --every K     print every K steps as well as at the end (default: the end only)\n"
    "  --fixed-until S  the first S steps on the fixed stepper, the rest on the configured one (the two\n"
    "                steppers compared from one state: the fixed path's after S steps)\n"
    "  --constants   print the contact constants the configuration gives (E_eff, G_eff, alpha, mu) and exit\n";

void print_constants(const char* pair, const tribo::ContactConstants& c) {
  std::printf("%s.youngs_eff %.17g\n%s.shear_eff %.17g\n%s.damping_alpha %.17g\n%s.friction %.17g\n", pair,
              c.youngs_eff, pair, c.shear_eff, pair, c.damping_alpha, pair, c.friction);
}

}  // namespace

int main(int argc, char** argv) {
  std::string rig_file = std::string(TRIBO_SOURCE_DIR) + "/config/rig.yaml", data_file;
  std::vector<tribo::Override> overrides;
  long steps = -1, every = 0, fixed_until = 0;
  bool constants = false;
  tribo::cli::Args args(argc, argv, "tribo_collide", kUsage);
  while (args.next()) {
    const std::string& arg = args.option();
    if (arg == "--constants") constants = true;
    else if (arg == "--data") data_file = args.value();
    else if (arg == "--config") rig_file = args.value();
    else if (arg == "--steps") steps = std::atol(args.value().c_str());
    else if (arg == "--every") every = std::atol(args.value().c_str());
    else if (arg == "--fixed-until") fixed_until = std::atol(args.value().c_str());
    else if (arg == "--set") overrides.push_back(args.override_value());
    else args.refuse("unknown option " + arg);
  }
  tribo::RigConfig config;
  try {
    config = tribo::load_config(rig_file, "", overrides);
    config.charging.enabled = false;  // mechanics only: the peer has no charges
  } catch (const tribo::ConfigError& e) {
    std::fprintf(stderr, "tribo_collide: configuration refused: %s\n", e.what());
    return 1;
  }
  tribo::DemSystem system(config);
  if (constants) {
    print_constants("bead_bead", system.bead_bead());
    print_constants("bead_box", system.bead_wall());
    return 0;
  }
  if (data_file.empty() || steps < 0 || every < 0 || fixed_until < 0) {
    std::fprintf(stderr, "tribo_collide: --data and --steps (>= 0) are required; --every and --fixed-until must be "
                 ">= 0\n%s", kUsage);
    return 2;
  }
  std::vector<tribo::DataFileBead> start;
  try {
    start = tribo::read_lammps_data(data_file);
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "tribo_collide: %s\n", e.what());
    return 1;
  }
  for (const tribo::DataFileBead& b : start) {
    // one bead kind, the configuration's: a file with others would be a different experiment
    if (std::abs(b.diameter - config.bead_diameter) > 1e-12 * config.bead_diameter ||
        std::abs(b.density - config.bead_material.density) > 1e-9 * config.bead_material.density) {
      std::fprintf(stderr,
                   "tribo_collide: %s: atom %ld has diameter %g m, density %g kg/m^3; allowed: the "
                   "configuration's bead.diameter %g m and bead.material.density %g kg/m^3\n",
                   data_file.c_str(), b.id, b.diameter, b.density, config.bead_diameter,
                   config.bead_material.density);
      return 1;
    }
    system.add_bead(b.x, b.y, b.z, 0.5 * b.diameter);
  }
  tribo::Beads& beads = system.beads();
  for (std::size_t i = 0; i < start.size(); ++i) {
    beads.vx[i] = start[i].vx; beads.vy[i] = start[i].vy; beads.vz[i] = start[i].vz;
    beads.wx[i] = start[i].wx; beads.wy[i] = start[i].wy; beads.wz[i] = start[i].wz;
  }
  if (config.drive.enabled) system.apply_drive(config.drive);
  const int configured_block_steps = config.stepper == tribo::RigConfig::Stepper::block ? config.block_steps : 0;
  if (fixed_until > 0) system.set_block_steps(0);
  for (long step = 0;; ++step) {
    if (fixed_until > 0 && step == fixed_until) system.set_block_steps(configured_block_steps);
    if ((every > 0 && step % every == 0) || step == steps) {
      const tribo::Beads& beads = std::as_const(system).beads();  // of now: fetched after the steps
      for (std::size_t i = 0; i < beads.size(); ++i)
        std::printf("%ld %zu %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", step, i + 1, beads.x[i],
                    beads.y[i], beads.z[i], beads.vx[i], beads.vy[i], beads.vz[i], beads.wx[i], beads.wy[i],
                    beads.wz[i]);
    }
    if (step == steps) break;
    system.step();
  }
  return 0;
}
