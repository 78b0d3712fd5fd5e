// tribo_bench: times the core on the vibrated bed (no ROS, no output but one JSON line), and
// optionally writes bead heights for the cross-check with LAMMPS. scripts/bench drives it.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "core/bed.h"
#include "core/config.h"

int main(int argc, char** argv) {
  std::string rig_file = std::string(TRIBO_SOURCE_DIR) + "/config/rig.yaml";
  std::vector<tribo::Override> overrides;
  double warm = 0.5, timed = 0.2, sample_every = 1e-3;  // s of sim time
  std::string heights_file, lammps_file, name = "mechanics";
  if (argc % 2 == 0) {
    std::fprintf(stderr, "tribo_bench: option %s needs a value\n", argv[argc - 1]);
    return 2;
  }
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string arg = argv[a], v = argv[a + 1];
    if (arg == "--config") rig_file = v;
    else if (arg == "--bed-mass") overrides.push_back({"bed.mass", v});
    else if (arg == "--set") {
      const auto eq = v.find('=');
      overrides.push_back({v.substr(0, eq), v.substr(eq + 1)});
    }
    else if (arg == "--warm") warm = std::atof(v.c_str());
    else if (arg == "--timed") timed = std::atof(v.c_str());
    else if (arg == "--heights") heights_file = v;
    else if (arg == "--export-lammps") lammps_file = v;
    else if (arg == "--name") name = v;
    else {
      std::fprintf(stderr, "tribo_bench: unknown option %s\n", arg.c_str());
      return 2;
    }
  }
  tribo::RigConfig config;
  try {
    config = tribo::load_config(rig_file, "", overrides);
    tribo::validate(config);
  } catch (const tribo::ConfigError& e) {
    std::fprintf(stderr, "tribo_bench: configuration refused: %s\n", e.what());
    return 1;
  }
  tribo::DemSystem system(config);
  const tribo::SettleReport settle = tribo::build_settled_bed(system, config);
  if (!lammps_file.empty()) {
    // the settled bed as a LAMMPS data file (atom_style sphere: id type diameter density x y z), so
    // that the peer starts from the very bed we start from
    std::ofstream f(lammps_file);
    f.precision(17);
    const tribo::Beads& b = system.beads();
    f << "settled tribo_rig bed, seed " << config.seed << "\n\n" << b.size() << " atoms\n1 atom types\n"
      << -config.box_radius - 1e-3 << ' ' << config.box_radius + 1e-3 << " xlo xhi\n"
      << -config.box_radius - 1e-3 << ' ' << config.box_radius + 1e-3 << " ylo yhi\n-0.005 0.3 zlo zhi\n\nAtoms\n\n";
    for (std::size_t i = 0; i < b.size(); ++i)
      f << i + 1 << " 1 " << 2 * b.radius[i] << ' ' << config.bead_material.density << ' ' << b.x[i] << ' '
        << b.y[i] << ' ' << b.z[i] << '\n';
  }
  const double dt = config.time_step;
  system.run(static_cast<std::uint64_t>(warm / dt));

  const std::uint64_t steps = static_cast<std::uint64_t>(timed / dt);
  const std::uint64_t sample = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(sample_every / dt));
  std::ofstream heights;
  if (!heights_file.empty()) heights.open(heights_file);
  std::vector<double> scratch;
  const auto start = std::chrono::steady_clock::now();
  if (heights_file.empty()) {
    system.run(steps);
  } else {
    heights << "# t_s mean_height_m p95_height_m max_height_m\n";
    for (std::uint64_t s = 0; s < steps; s += sample) {
      system.run(sample);
      const tribo::HeightStats h = tribo::bead_heights(system.beads(), scratch);
      heights << system.time() << ' ' << h.mean << ' ' << h.p95 << ' ' << h.max << '\n';
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  struct rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  const double n = static_cast<double>(system.beads().size());
  std::printf("{\"name\": \"%s_%d\", \"beads\": %d, \"ns_per_particle_step\": %.4f, "
              "\"real_time_factor\": %.4f, \"peak_rss_mb\": %.2f, \"steps\": %llu, \"settled\": %s, "
              "\"neighbour_builds\": %llu}\n",
              name.c_str(), int(n), int(n), 1e9 * wall / (n * steps), timed / wall,
              usage.ru_maxrss / 1024.0, static_cast<unsigned long long>(steps),
              settle.settled ? "true" : "false",
              static_cast<unsigned long long>(system.neighbours().builds()));
  return 0;
}
