// tribo_bench: times the core on the vibrated bed (no ROS, no output but one JSON line), and
// optionally writes bead heights for the cross-check with LAMMPS. scripts/bench drives it.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "core/checkpoint_file.h"
#include "core/bed.h"
#include "core/config.h"
#include "core/direct_sum.h"
#include "core/field.h"
#include "core/lammps_data.h"
#include "core/step_guard.h"
#include "tools/cli.h"

namespace {

// For TRIBO_FIELD_TRACE: the bead that contributes most to the RMS relative error of the held field against
// the direct sum (ex, ey, ez), its relative error, its |E| against the median |E| and its share of the sum of
// squares (one bead whose |E| nearly cancels, or all a little off), to stderr, ending the instant's line.
void trace_worst_bead(const std::vector<double>& held_x, const std::vector<double>& held_y,
                      const std::vector<double>& held_z, const std::vector<double>& ex, const std::vector<double>& ey,
                      const std::vector<double>& ez) {
  const std::size_t n = ex.size();
  if (n == 0) {
    std::fprintf(stderr, "\n");
    return;
  }
  std::vector<double> magnitude(n);
  double worst = 0, total = 0;
  std::size_t at = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e2 = ex[i] * ex[i] + ey[i] * ey[i] + ez[i] * ez[i];
    const double dx = held_x[i] - ex[i], dy = held_y[i] - ey[i], dz = held_z[i] - ez[i];
    const double relative2 = e2 > 0 ? (dx * dx + dy * dy + dz * dz) / e2 : 0.0;
    magnitude[i] = std::sqrt(e2);
    total += relative2;
    if (relative2 > worst) {
      worst = relative2;
      at = i;
    }
  }
  const double own = magnitude[at];
  std::nth_element(magnitude.begin(), magnitude.begin() + n / 2, magnitude.end());
  std::fprintf(stderr, "   worst bead %zu: relative %.3e, |E| %.3g of the median, %.2f of the sum of squares\n", at,
               std::sqrt(worst), magnitude[n / 2] > 0 ? own / magnitude[n / 2] : 0.0, total > 0 ? worst / total : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  std::string rig_file = std::string(TRIBO_SOURCE_DIR) + "/config/rig.yaml";
  std::vector<tribo::Override> overrides;
  double warm = 0.5, timed = 0.2, sample_every = 1e-3;  // s of sim time
  double jitter = 0;                                      // m/s
  bool timed_reference = false;  // time the reference field path (after a production warm-up)
  int field_snapshots = 0;  // after the timed run: RMS relative error of the field at this many instants
  std::string heights_file, lammps_file, name = "mechanics";
  std::string coulomb_file;  // the beads' charges and Coulomb forces (direct sum), for LAMMPS on a charged bed
  bool guards = false;
  std::string settled_file;  // a checkpoint of the settled bed: read if it exists, else written (saves the settling)
  std::string save_file;     // a checkpoint of the state at the end (scripts/bench's charged beds)
  double progress_every = 0;  // s of wall time between progress lines on stderr during the warm-up (0: none)
  tribo::cli::Args args(argc, argv, "tribo_bench", "");
  while (args.next()) {
    const std::string& arg = args.option();
    if (arg == "--set") {
      overrides.push_back(args.override_value());
      continue;
    }
    const std::string v = args.value();  // every other option takes a value
    if (arg == "--config") rig_file = v;
    else if (arg == "--bed-mass") overrides.push_back({"bed.mass", v});
    else if (arg == "--warm") warm = std::atof(v.c_str());
    else if (arg == "--timed") timed = std::atof(v.c_str());
    else if (arg == "--heights") heights_file = v;
    else if (arg == "--export-lammps") lammps_file = v;
    else if (arg == "--export-coulomb") coulomb_file = v;
    else if (arg == "--name") name = v;
    else if (arg == "--jitter") jitter = std::atof(v.c_str());
    else if (arg == "--settled") settled_file = v;
    else if (arg == "--save") save_file = v;
    else if (arg == "--field-error") field_snapshots = std::atoi(v.c_str());
    else if (arg == "--progress") progress_every = std::atof(v.c_str());
    else if (arg == "--guards") {  // time the step with the step guards after each step, as the runner runs it
      if (v != "on" && v != "off") args.refuse("--guards " + v + ": allowed: on, off");
      guards = v == "on";
    }
    else if (arg == "--timed-path") {
      if (v != "reference" && v != "production") args.refuse("--timed-path " + v + ": allowed: reference, production");
      timed_reference = v == "reference";
    }
    else args.refuse("unknown option " + arg);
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
  tribo::SettleReport settle;
  std::ifstream settled_in(settled_file);
  if (!settled_file.empty() && settled_in) {
    try {
      system.restore(settled_in);
      settle.settled = true;
    } catch (const std::runtime_error& e) {
      std::fprintf(stderr, "tribo_bench: %s: %s\n", settled_file.c_str(), e.what());
      return 1;
    }
  } else {
    settle = tribo::build_settled_bed(system, config);
    if (!settled_file.empty()) {
      std::ofstream out(settled_file);
      system.save(out);
    }
  }
  if (jitter > 0) {
    // A settled bed starts in lockstep: identical beads at rest bounce identically until contacts
    // break the symmetry, and how soon that happens depends on round-off. The cross-check gives both
    // codes the same seeded random velocities (uniform in ±jitter per component) and no contact history.
    tribo::Random rng(config.seed + 0x6a177e5);
    tribo::Beads& b = system.beads();
    for (std::size_t i = 0; i < b.size(); ++i) {
      b.vx[i] = rng.uniform(-jitter, jitter);
      b.vy[i] = rng.uniform(-jitter, jitter);
      b.vz[i] = rng.uniform(-jitter, jitter);
    }
    system.reset_contacts();
  }
  if (!lammps_file.empty()) {
    // the settled bed as a LAMMPS data file (atom_style sphere: id type diameter density x y z), so
    // that the peer starts from the very bed we start from
    std::ofstream f(lammps_file);
    tribo::write_lammps_data(f, "settled tribo_rig bed, seed " + std::to_string(config.seed), system.beads(),
                             config.bead_material.density, config.box_radius + 1e-3, -0.005, 0.3);
  }
  if (!coulomb_file.empty()) {
    // each bead's charge and the Coulomb force on it from all the others (the direct sum, docs/model.md §4;
    // no applied field), so that LAMMPS can run the same charged bed: its forces held (fix addforce) or its
    // charges held (pair coul/cut). scripts/bench reads it.
    const tribo::Beads& b = static_cast<const tribo::DemSystem&>(system).beads();
    std::vector<double> ex(b.size()), ey(b.size()), ez(b.size());
    tribo::direct_field(b, ex.data(), ey.data(), ez.data());
    std::FILE* f = std::fopen(coulomb_file.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "tribo_bench: cannot write %s\n", coulomb_file.c_str());
      return 1;
    }
    std::fprintf(f, "# id charge_C fx_N fy_N fz_N: the Coulomb force on each bead from the others, t = %.9g s\n",
                 system.time());
    for (std::size_t i = 0; i < b.size(); ++i)
      std::fprintf(f, "%zu %.17g %.17g %.17g %.17g\n", i + 1, b.charge[i], b.charge[i] * ex[i], b.charge[i] * ey[i],
                   b.charge[i] * ez[i]);
    if (std::fclose(f) != 0) {
      std::fprintf(stderr, "tribo_bench: cannot write %s\n", coulomb_file.c_str());
      return 1;
    }
  }
  const double dt = config.time_step;
  const std::uint64_t warm_steps = static_cast<std::uint64_t>(warm / dt);
  if (progress_every > 0) {
    // long warm-ups (a stage of scripts/bench's charged 8 g bed takes half an hour): a line every progress_every s of wall time
    const auto begin = std::chrono::steady_clock::now();
    auto last = begin;
    const std::uint64_t chunk = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(1e-3 / dt));
    for (std::uint64_t done = 0; done < warm_steps;) {
      const std::uint64_t n = std::min(chunk, warm_steps - done);
      system.run(n);
      done += n;
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last).count() >= progress_every || done == warm_steps) {
        last = now;
        const double wall = std::chrono::duration<double>(now - begin).count();
        std::fprintf(stderr, "[tribo_bench] warm-up: %.1f of %.1f s of sim time in %.0f s of wall time, about %.0f min left\n",
                     done * dt, warm_steps * dt, wall, wall / done * (warm_steps - done) / 60);
      }
    }
  } else {
    system.run(warm_steps);
  }
  if (timed_reference) system.set_reference_field(true);

  const std::uint64_t steps = static_cast<std::uint64_t>(timed / dt);
  const std::uint64_t sample = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(sample_every / dt));
  std::ofstream heights;
  if (!heights_file.empty()) heights.open(heights_file);
  std::vector<double> scratch;
  // the beads are read through the const view: the mutable one ends the block stepper's interval
  const tribo::DemSystem& view = system;
  const std::uint64_t refreshes_before = system.field().refreshes(), moved_before = system.field().moved_charges(),
                      near_before = system.field().near_refreshes(), rebases_before = system.field().rebases();
  const std::uint64_t fine_before = system.flight_plan().active_bead_steps,
                      bead_steps_before = system.flight_plan().bead_steps, plans_before = system.flight_plan().plans,
                      touching_before = system.flight_plan().touching_bead_steps,
                      field_ends_before = system.flight_plan().field_ends,
                      plan_rebases_before = system.flight_plan().field_rebases;
  const auto start = std::chrono::steady_clock::now();
  if (guards) {
    tribo::GuardedStepper stepper(system, tribo::StepLimits());
    for (std::uint64_t s = 0; s < steps; ++s)
      if (const auto fault = stepper.step()) {
        std::fprintf(stderr, "tribo_bench: %s\n", fault->message().c_str());
        return 1;
      }
  } else if (heights_file.empty()) {
    system.run(steps);
  } else {
    heights << "# t_s mean_height_m p95_height_m max_height_m\n";
    for (std::uint64_t s = 0; s < steps; s += sample) {
      system.run(sample);
      const tribo::HeightStats h = tribo::bead_heights(view.beads(), scratch);
      heights << system.time() << ' ' << h.mean << ' ' << h.p95 << ' ' << h.max << '\n';
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // how the production field spent the timed run: refreshes and exactly-added charge moves per step
  const double refreshes_per_step = double(system.field().refreshes() - refreshes_before) / double(steps);
  const double moved_per_step = double(system.field().moved_charges() - moved_before) / double(steps);
  const double near_per_step = double(system.field().near_refreshes() - near_before) / double(steps);
  // early refreshes made by re-basing a few beads instead of the all-pairs sum
  const double rebases_per_step = double(system.field().rebases() - rebases_before) / double(steps);
  // the block stepper: the share of bead-steps on the fine level (1 for the fixed stepper), plans per step
  const std::uint64_t bead_steps = system.flight_plan().bead_steps - bead_steps_before;
  const double fine_share =
      bead_steps ? double(system.flight_plan().active_bead_steps - fine_before) / double(bead_steps) : 1.0;
  // of them, the beads in a contact at their plan's start (−1: the fixed stepper)
  const double touching_share =
      bead_steps ? double(system.flight_plan().touching_bead_steps - touching_before) / double(bead_steps) : -1.0;
  const double plans_per_step = double(system.flight_plan().plans - plans_before) / double(steps);
  // the plans that ended because active beads left the field's extrapolation
  const double field_ends_per_step = double(system.flight_plan().field_ends - field_ends_before) / double(steps);
  // the times a few active beads were re-based in the field instead
  const double field_rebases_in_plans = double(system.flight_plan().field_rebases - plan_rebases_before) / double(steps);
  // the production field against the direct sum at the same instant (docs/model.md §4), worst snapshot. The
  // step computes the field before its charge exchange, so the direct sum takes the charges from before
  // the last step's exchange (the positions are the same: the last half-kick does not move the beads).
  double field_error = -1;         // RMS over the beads of |ΔE_i|/|E_i|
  double field_error_global = -1;  // |ΔE| / |E| over all beads together
  if (field_snapshots > 0 && system.charging_enabled()) {
    std::vector<double> ex, ey, ez, held_x, held_y, held_z;
    tribo::Beads before;
    field_error = field_error_global = 0;
    for (int k = 0; k < field_snapshots; ++k) {
      system.run(1012);  // not a multiple of the refresh interval
      before = view.beads();
      system.step();
      before.x = view.beads().x;
      before.y = view.beads().y;
      before.z = view.beads().z;
      // the field each bead steps with (the block stepper's flying beads: the one their flights follow)
      view.stepping_field(held_x, held_y, held_z);
      const std::size_t n = before.size();
      ex.assign(n, 0); ey.assign(n, 0); ez.assign(n, 0);
      tribo::direct_field(before, ex.data(), ey.data(), ez.data());
      const tribo::FieldError error =
          tribo::field_error(held_x.data(), held_y.data(), held_z.data(), ex.data(), ey.data(), ez.data(), n);
      if (std::getenv("TRIBO_FIELD_TRACE")) {
        std::fprintf(stderr, "t %.5f rms %.3e global %.3e", system.time(), error.rms_relative, error.global);
        trace_worst_bead(held_x, held_y, held_z, ex, ey, ez);
      }
      field_error = std::max(field_error, error.rms_relative);
      field_error_global = std::max(field_error_global, error.global);
    }
  }
  if (!save_file.empty()) {
    try {
      tribo::write_checkpoint(system, save_file);
    } catch (const std::runtime_error& e) {
      std::fprintf(stderr, "tribo_bench: %s\n", e.what());
      return 1;
    }
  }
  struct rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  const double n = static_cast<double>(system.beads().size());
  std::printf("{\"name\": \"%s_%d\", \"beads\": %d, \"ns_per_particle_step\": %.4f, "
              "\"real_time_factor\": %.4f, \"peak_rss_mb\": %.2f, \"steps\": %llu, \"settled\": %s, "
              "\"neighbour_builds\": %llu, \"charging\": %s, \"field_rms_error\": %.3e, "
              "\"field_global_error\": %.3e, \"field_refreshes_per_step\": %.4f, "
              "\"field_moved_charges_per_step\": %.3f, \"field_split\": %s, \"field_near_refreshes_per_step\": %.4f, "
              "\"stepper\": \"%s\", \"fine_share\": %.4f, \"touching_share\": %.4f, \"plans_per_step\": %.4f, "
              "\"field_plan_ends_per_step\": %.4f, \"field_rebases_per_step\": %.4f, \"field_plan_rebases_per_step\": %.4f}\n",
              name.c_str(), int(n), int(n), 1e9 * wall / (n * steps), timed / wall,
              usage.ru_maxrss / 1024.0, static_cast<unsigned long long>(steps),
              settle.settled ? "true" : "false",
              static_cast<unsigned long long>(system.neighbours().builds()),
              system.charging_enabled() ? "true" : "false", field_error, field_error_global, refreshes_per_step,
              moved_per_step, system.field().split() ? "true" : "false", near_per_step,
              system.block_stepping() ? "block" : "fixed", fine_share, touching_share, plans_per_step,
              field_ends_per_step, rebases_per_step, field_rebases_in_plans);
  return 0;
}
