// Rig configuration (config/rig.yaml, config/charging.yaml): every key checked on load against its row
// in the schema (core/config_schema.h), which also holds each key's default, range, unit and meaning.
// The members' initial values below are those defaults (ConfigSchemaTest.CodeDefaultsAreTheSchemaDefaults).
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "core/calibrated.h"
#include "core/contact_law.h"
#include "core/field_settings.h"
#include "core/shaker.h"

namespace tribo {

// A configuration that cannot run: the message names key, value, allowed range and file.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct ShakerEnvelope {  // what the hardware can do (docs/rig.md, mini-shaker defaults)
  double max_amplitude = 3e-3;            // m
  double min_frequency = 1;               // Hz
  double max_frequency = 200;             // Hz
  double max_relative_acceleration = 10;  // Γ = Aω²/g
};

struct ChargingConfig {  // docs/model.md §5
  bool enabled = false;  // mechanics only unless a charging file (config/charging.yaml) turns it on
  double tunnelling_distance = TRIBO_CALIBRATED_TUNNELLING_DISTANCE;  // δc, m, as calibrated (calibrated.h)
  double relaxation_fraction = TRIBO_CALIBRATED_RELAXATION_FRACTION;  // K_r per 1 µs step, as calibrated
  double initial_charge = 0;          // q0 per bead, C
  FieldSettings field;                // how the field is computed (reference or production path)
  // Optional fields (docs/model.md §4), off by default; both act on beads and at contacts.
  bool plate_field = false;                      // field of the plate's charge as a uniform disc
  std::array<double, 3> external_field{0, 0, 0};  // V/m, uniform
};

// The virtual Faraday cup + electrometer (docs/rig.md): what the instrument adds to the true charge.
struct ElectrometerConfig {
  double rate = 10;              // Hz of sim time, electrometer/reading
  double range = 2e-6;           // C, full scale; |reading| above it is over-range
  double resolution = 0;         // C, readings are multiples of it (0: exact)
  double noise = 0;              // C, standard deviation of Gaussian noise per reading
  double offset = 0;             // C, added to every reading
  double drift = 0;              // C/s of sim time, added as drift × t
  double stale_after = 1.0;      // s of sim time without bed/charge before readings are invalid
};

struct RigConfig {
  // docs/model.md §1
  double bead_diameter = 2e-3;  // m
  Material bead_material{4.62e10, 0.24, 2500, 4.40};
  Material box_material{1.3e9, 0.46, 910, 4.90};
  double box_radius = 0.025;    // m, inner radius of the cylinder
  double wall_height = 0.05;    // m, height of the side wall above the plate (contact law: infinite)
  // m, the side wall's radius of curvature in its contact law: 0 = flat (docs/model.md §1), < 0 concave.
  // A probe for the cross-check: LAMMPS's zcylinder wall takes −2 × its radius.
  double side_wall_contact_radius = 0;
  bool lid_enabled = false;
  double lid_height = 0.03;     // m, lid above the plate's mean position, moving with the box
  ContactPairProperties bead_bead{0.17, 0.91};
  ContactPairProperties bead_box{0.23, 0.60};
  double gravity = 9.81;        // m/s^2, along −z

  // docs/model.md §2
  double time_step = 1e-6;         // s
  double neighbour_skin = 5e-4;    // m, Verlet-list skin
  double max_impact_speed = 0.5;   // m/s, largest impact speed expected, for the time-step check
  // fixed: every bead at every time step (the reference); block: a bead steps at the time step only while
  // it touches something or could within its flight (docs/physics.md, "Block time steps")
  enum class Stepper { fixed, block };
  Stepper stepper = Stepper::fixed;
  int block_steps = 64;            // time steps of a bead's longest flight, a power of two
  // a plan with at least this share of the beads active steps every bead on the fixed path's whole-bed
  // loops until its end (a charged bed pressed on the side wall: the active list costs more); 0: never
  double block_dense_share = 0.7;
  // a plan below block_dense_share with at least this share of the beads active runs its steps' loops (kicks,
  // drifts, gravity, q E) over every bead, the flying ones masked (whole arrays vectorise; the active list
  // gathers); 0: never
  double block_masked_share = 0.35;

  // docs/model.md §8
  double bed_mass = 1e-3;             // kg
  std::uint64_t seed = 1;
  double settle_time_max = 2.0;       // s, give up settling after this
  double settle_speed = 2e-3;         // m/s, settled when the RMS bead speed is below this

  // docs/model.md §3, docs/rig.md
  ShakerDrive drive;                  // the drive from t = 0
  ShakerEnvelope envelope;
  double sensor_noise = 0;            // m, standard deviation of the laser sensor's displacement noise

  ElectrometerConfig electrometer;

  ChargingConfig charging;

  // outputs (rates in Hz of sim time)
  double particle_states_rate = 50;
  double shaker_state_rate = 1000;
  double bed_charge_rate = 100;
  double collision_stats_rate = 10;
  double collision_window = 3.0;      // s, moving window of collisions/stats (docs/model.md §6)
  double tf_rate = 100;               // Hz: rig → plate transform (nodes only)
  bool compress_lz4 = false;
  double duration = 20;               // s of vibration after settling

  std::string source = "(defaults)";  // file(s) it was read from, for messages

  double bead_radius() const { return 0.5 * bead_diameter; }
  double bead_mass() const;
  int bead_count() const;             // N = round(m_b / m_particle)
};

// A value given on a command line or as a launch argument: `key` as in rig.yaml ("bed.mass").
struct Override {
  std::string key, value;
};

// A tool's `--set KEY=VALUE`: false (and nothing in `out`) when the text is not of that form.
bool parse_override(const std::string& text, Override& out);

// Reads `rig_file` (and `charging_file` when non-empty) over the defaults, then the overrides (keys
// of rig.yaml), checking every key; throws ConfigError.
RigConfig load_config(const std::string& rig_file, const std::string& charging_file = "",
                      const std::vector<Override>& overrides = {});

// The same from parsed YAML trees (the ROS nodes get them from the parameter server); `rig_name` and
// `charging_name` name where they came from in messages. An undefined charging tree: charging defaults.
RigConfig load_config_trees(const YAML::Node& rig, const std::string& rig_name, const YAML::Node& charging,
                            const std::string& charging_name, const std::vector<Override>& overrides = {});

// Cross-key checks: the bed fits in the box, the time step resolves the stiffest contact, the
// drive is inside the envelope. Throws ConfigError; returns warnings (one line each).
std::string validate(const RigConfig& config);

// Largest time step accepted: a fifth of the shortest Hertz contact at max_impact_speed.
// The fewest steps a contact may last before validate() warns: at this resolution a head-on impact
// still rebounds within 2% of its e (ContactDurationTest.RestitutionHoldsAtTheWarningResolution); the
// default 1e-6 s resolves the glass–glass contact at 0.5 m/s in 8.1 steps, and at 2 m/s in 6.2.
constexpr double kMinContactSteps = 6;
double time_step_limit(const RigConfig& config);
double shortest_contact_duration(const RigConfig& config);

// Why a drive is outside the envelope (empty when inside).
std::string envelope_violation(const ShakerEnvelope& envelope, double frequency, double amplitude,
                               double gravity);

}  // namespace tribo
