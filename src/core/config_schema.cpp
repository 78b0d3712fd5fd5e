#include "core/config_schema.h"

#include "core/calibrated.h"

#include <cmath>
#include <sstream>
#include <type_traits>

namespace tribo {

const char* config_file_name(ConfigFile file) {
  return file == ConfigFile::rig ? "config/rig.yaml" : "config/charging.yaml";
}

std::string config_number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

namespace {

// A whole number exactly, however large ("4294967295", not "4.29497e+09").
std::string whole_number(double v) { return std::to_string(static_cast<long long>(v)); }

}  // namespace

bool KeyRange::contains(double v) const {
  return std::isfinite(v) && (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max);
}

std::string KeyRange::allowed(const std::string& unit) const {
  const std::string u = unit.empty() ? "" : " " + unit;
  return config_number(min) + u + (min_open ? " < value " : " <= value ") + (max_open ? "< " : "<= ") +
         config_number(max) + u;
}

std::string KeyRange::interval() const {
  return std::string(min_open ? "(" : "[") + config_number(min) + ", " + config_number(max) + (max_open ? ")" : "]");
}

std::string ConfigKey::override_key() const { return file == ConfigFile::charging ? "charging." + path : path; }

const char* ConfigKey::type_name() const {
  switch (type) {
    case KeyType::real: return "float";
    case KeyType::integer: return "int";
    case KeyType::flag: return "bool";
    case KeyType::word: return "enum";
    case KeyType::vector3: return "vector3";
  }
  return "?";
}

std::string ConfigKey::range_text() const {
  switch (type) {
    case KeyType::real: return range.interval();
    case KeyType::integer: return "integer in [" + whole_number(range.min) + ", " + whole_number(range.max) + "]";
    case KeyType::flag: return "true or false";
    case KeyType::word: {
      std::string all;
      for (std::size_t k = 0; k < words.size(); ++k)
        all += (k == 0 ? "" : k + 1 == words.size() ? " or " : ", ") + words[k];
      return all;
    }
    case KeyType::vector3: return "[x, y, z], each in " + range.interval();
  }
  return "";
}

namespace {

// The rows, written down once. `at` gives the member of RigConfig a key is kept in.
#define TRIBO_AT(member) [](RigConfig& c) -> auto& { return c.member; }

// Open below, closed above: min < value <= max.
KeyRange over(double min, double max) { return {min, max, true, false}; }
// Closed: min <= value <= max.
KeyRange within(double min, double max) { return {min, max, false, false}; }

// Reading through the same accessor as writing; the accessor only forms a reference.
template <class At>
auto& member(const RigConfig& c, At at) {
  return at(const_cast<RigConfig&>(c));
}

class SchemaBuilder {
 public:
  explicit SchemaBuilder(ConfigFile file) : file_(file) {}

  // a comment line before the next key, opening a group in a flat file
  SchemaBuilder& heading(const char* text) {
    heading_ = text;
    return *this;
  }

  template <class At>
  void real(const std::string& path, const char* default_text, KeyRange range, const char* unit,
            const std::string& meaning, At at) {
    ConfigKey& k = add(path, KeyType::real, default_text, unit, meaning);
    k.range = range;
    k.store = [at](RigConfig& c, const KeyValue& v) { at(c) = std::get<double>(v); };
    k.stored = [at](const RigConfig& c) { return KeyValue(member(c, at)); };
  }
  // into an int or a std::uint64_t member; `min`, `max` inclusive
  template <class At>
  void integer(const char* path, const char* default_text, double min, double max, const char* unit,
               const char* meaning, At at) {
    ConfigKey& k = add(path, KeyType::integer, default_text, unit, meaning);
    k.range = within(min, max);
    k.store = [at](RigConfig& c, const KeyValue& v) {
      auto& target = at(c);
      target = static_cast<std::decay_t<decltype(target)>>(std::get<long long>(v));
    };
    k.stored = [at](const RigConfig& c) { return KeyValue(static_cast<long long>(member(c, at))); };
  }
  template <class At>
  void flag(const char* path, const char* default_text, const char* meaning, At at) {
    ConfigKey& k = add(path, KeyType::flag, default_text, "", meaning);
    k.store = [at](RigConfig& c, const KeyValue& v) { at(c) = std::get<bool>(v); };
    k.stored = [at](const RigConfig& c) { return KeyValue(member(c, at)); };
  }
  // one of `words`, kept as its index in them (a bool for two words)
  template <class At>
  void word(const char* path, const char* default_text, std::vector<std::string> words, const char* meaning, At at) {
    ConfigKey& k = add(path, KeyType::word, default_text, "", meaning);
    k.words = words;
    k.store = [at, words](RigConfig& c, const KeyValue& v) {
      auto& target = at(c);
      for (std::size_t i = 0; i < words.size(); ++i)
        if (words[i] == std::get<std::string>(v)) target = static_cast<std::decay_t<decltype(target)>>(i);
    };
    k.stored = [at, words](const RigConfig& c) {
      return KeyValue(words.at(static_cast<std::size_t>(member(c, at))));
    };
  }
  // three numbers [x, y, z], each in `range`
  template <class At>
  void vector3(const char* path, const char* default_text, KeyRange range, const char* unit, const char* meaning,
               At at) {
    ConfigKey& k = add(path, KeyType::vector3, default_text, unit, meaning);
    k.range = range;
    k.store = [at](RigConfig& c, const KeyValue& v) { at(c) = std::get<std::array<double, 3>>(v); };
    k.stored = [at](const RigConfig& c) { return KeyValue(member(c, at)); };
  }

  std::vector<ConfigKey> keys;

 private:
  ConfigKey& add(const std::string& path, KeyType type, const char* default_text, const char* unit,
                 const std::string& meaning) {
    ConfigKey k;
    k.path = path;
    k.file = file_;
    k.type = type;
    k.default_text = default_text;
    k.unit = unit;
    k.meaning = meaning;
    k.heading = heading_;
    heading_.clear();
    keys.push_back(std::move(k));
    return keys.back();
  }

  ConfigFile file_;
  std::string heading_;
};

// config/rig.yaml: the rig (docs/model.md §1–3, docs/rig.md)

const KeyRange kWorkFunction = within(0, 20);  // eV

// SECTION.material's keys and SECTION.work_function: one set of ranges for every material
template <class At>
void material(SchemaBuilder& k, const std::string& section, const char* youngs_modulus, const char* poisson_ratio,
              const char* density, const char* work_function, At at) {
  const std::string of = " of the " + (section == "bead" ? std::string("beads") : section);
  k.real(section + ".material.youngs_modulus", youngs_modulus, over(0, 1e13), "Pa", "Young's modulus" + of,
         [at](RigConfig& c) -> double& { return at(c).youngs_modulus; });
  k.real(section + ".material.poisson_ratio", poisson_ratio, within(-0.99, 0.5), "", "Poisson's ratio" + of,
         [at](RigConfig& c) -> double& { return at(c).poisson_ratio; });
  k.real(section + ".material.density", density, over(0, 3e4), "kg/m^3", "density" + of,
         [at](RigConfig& c) -> double& { return at(c).density; });
  k.real(section + ".work_function", work_function, kWorkFunction, "eV",
         "work function" + of + " (charging.yaml's work_function_" + section + " replaces it)",
         [at](RigConfig& c) -> double& { return at(c).work_function; });
}

// contacts.PAIR's keys
template <class At>
void contact_pair(SchemaBuilder& k, const std::string& pair, const char* friction, const char* restitution,
                  const std::string& between, At at) {
  k.real("contacts." + pair + ".friction", friction, within(0, 10), "", "Coulomb friction coefficient " + between,
         [at](RigConfig& c) -> double& { return at(c).friction; });
  k.real("contacts." + pair + ".restitution", restitution, over(0, 1), "", "normal restitution " + between,
         [at](RigConfig& c) -> double& { return at(c).restitution; });
}

void rig_keys(SchemaBuilder& k) {
  k.real("bead.diameter", "2.0e-3", over(0, 0.02), "m", "diameter of every bead; below box.inner_radius",
         TRIBO_AT(bead_diameter));
  material(k, "bead", "4.62e10", "0.24", "2500", "4.40", TRIBO_AT(bead_material));
  k.real("box.inner_radius", "0.025", over(0, 1), "m", "inner radius of the cylinder", TRIBO_AT(box_radius));
  k.real("box.wall_height", "0.05", over(0, 2), "m",
         "side wall above the plate, for the fit check (the contact law's wall is unbounded)",
         TRIBO_AT(wall_height));
  k.real("box.side_wall_contact_radius", "0", within(-10, 0), "m",
         "side wall curvature in its contact law: 0 flat (docs/model.md), < 0 concave, below -bead.diameter "
         "(a cross-check probe)",
         TRIBO_AT(side_wall_contact_radius));
  material(k, "box", "1.3e9", "0.46", "910", "4.90", TRIBO_AT(box_material));
  k.flag("box.lid.enabled", "false", "a lid closes the cup at box.lid.height", TRIBO_AT(lid_enabled));
  k.real("box.lid.height", "0.03", over(0, 2), "m",
         "lid above the plate's mean position, moving with the box; above bead.diameter and the bed",
         TRIBO_AT(lid_height));
  contact_pair(k, "bead_bead", "0.17", "0.91", "between beads", TRIBO_AT(bead_bead));
  contact_pair(k, "bead_box", "0.23", "0.60", "between a bead and the box", TRIBO_AT(bead_box));
  k.real("gravity", "9.81", within(0, 100), "m/s^2", "gravitational acceleration, along -z", TRIBO_AT(gravity));
  k.real("integration.time_step", "1.0e-6", over(0, 1e-3), "s",
         "time step (the source's); at most a fifth of the shortest Hertz contact, warned below 6 steps per contact",
         TRIBO_AT(time_step));
  k.real("integration.neighbour_skin", "5.0e-4", over(0, 0.01), "m", "Verlet-list skin", TRIBO_AT(neighbour_skin));
  k.real("integration.max_impact_speed", "0.5", over(0, 100), "m/s",
         "largest impact speed expected, for the time-step check", TRIBO_AT(max_impact_speed));
  k.word("integration.stepper", "fixed", {"fixed", "block"},
         "fixed: every bead at every time step (the reference); block: a bead at the time step only while it "
         "touches something or could, else in closed-form flight (see block_dense_share)",
         TRIBO_AT(stepper));
  k.integer("integration.block_steps", "64", 1, 4096, "time steps",
            "the block stepper's longest flight between two syncs of a bead, a power of two", TRIBO_AT(block_steps));
  k.real("integration.block_dense_share", "0.7", within(0, 1), "",
         "a block plan with at least this share of the beads active (touching something or could) steps every "
         "bead as the fixed stepper does until the plan ends, cheaper when most beads are in contact (0: never)",
         TRIBO_AT(block_dense_share));
  k.real("integration.block_masked_share", "0.35", within(0, 1), "",
         "a block plan below block_dense_share with at least this share of the beads active runs its steps' "
         "loops (kicks, drifts, gravity, q E) over every bead, the flying ones masked: the same run, cheaper once "
         "many beads are active (0: never)",
         TRIBO_AT(block_masked_share));
  k.real("bed.mass", "1.0e-3", over(0, 1), "kg",
         "bed mass: round(mass / bead mass) beads (1 g → 95, 8 g → 764); the settled bed must fit",
         TRIBO_AT(bed_mass));
  k.integer("bed.seed", "1", 0, 4294967295.0, "", "seed of the random bed", TRIBO_AT(seed));
  k.real("bed.settle_time_max", "2.0", over(0, 100), "s", "sim time after which settling gives up",
         TRIBO_AT(settle_time_max));
  k.real("bed.settle_speed", "2.0e-3", over(0, 1), "m/s", "settled when the RMS bead speed is below this",
         TRIBO_AT(settle_speed));
  k.flag("shaker.enabled", "true", "the shaker drives the box from t = 0", TRIBO_AT(drive.enabled));
  k.real("shaker.frequency", "20", over(0, 1e4), "Hz", "drive frequency, inside shaker.envelope",
         TRIBO_AT(drive.frequency));
  k.real("shaker.amplitude", "1.5e-3", within(0, 0.1), "m",
         "drive amplitude A, inside shaker.envelope (the default's Γ = Aω²/g ≈ 2.41)", TRIBO_AT(drive.amplitude));
  k.real("shaker.phase", "0", within(-2 * M_PI, 2 * M_PI), "rad", "phase of the drive at t = 0 (within ±2π)",
         TRIBO_AT(drive.phase));
  k.real("shaker.ramp_duration", "0", within(0, 1e4), "s", "linear ramp of the amplitude from rest to shaker.amplitude",
         TRIBO_AT(drive.ramp_duration));
  k.real("shaker.envelope.max_amplitude", "3.0e-3", over(0, 0.1), "m", "largest amplitude the shaker takes",
         TRIBO_AT(envelope.max_amplitude));
  k.real("shaker.envelope.min_frequency", "1", over(0, 1e4), "Hz", "lowest frequency; at most max_frequency",
         TRIBO_AT(envelope.min_frequency));
  k.real("shaker.envelope.max_frequency", "200", over(0, 1e4), "Hz", "highest frequency",
         TRIBO_AT(envelope.max_frequency));
  k.real("shaker.envelope.max_relative_acceleration", "10", over(0, 1000), "", "largest Γ = Aω²/g",
         TRIBO_AT(envelope.max_relative_acceleration));
  k.real("shaker.sensor_noise", "0", within(0, 1e-3), "m",
         "standard deviation of the laser sensor's displacement reading", TRIBO_AT(sensor_noise));
  k.real("electrometer.rate", "10", over(0, 1e4), "Hz", "readings per second of sim time on electrometer/reading",
         TRIBO_AT(electrometer.rate));
  k.real("electrometer.range", "2.0e-6", over(0, 1), "C", "full scale; beyond it the reading is flagged over-range",
         TRIBO_AT(electrometer.range));
  k.real("electrometer.resolution", "0", within(0, 1e-6), "C", "readings are multiples of it (0: exact)",
         TRIBO_AT(electrometer.resolution));
  k.real("electrometer.noise", "0", within(0, 1e-6), "C", "standard deviation of Gaussian noise per reading",
         TRIBO_AT(electrometer.noise));
  k.real("electrometer.offset", "0", within(-1e-6, 1e-6), "C", "added to every reading",
         TRIBO_AT(electrometer.offset));
  k.real("electrometer.drift", "0", within(-1e-6, 1e-6), "C/s", "added as drift × sim time",
         TRIBO_AT(electrometer.drift));
  k.real("electrometer.stale_after", "1.0", over(0, 1e4), "s",
         "sim time without bed/charge before a reading is marked invalid", TRIBO_AT(electrometer.stale_after));
  k.real("output.particle_states_rate", "50", within(0, 1e5), "Hz", "particles/states", TRIBO_AT(particle_states_rate));
  k.real("output.shaker_state_rate", "1000", within(0, 1e5), "Hz", "shaker/state", TRIBO_AT(shaker_state_rate));
  k.real("output.bed_charge_rate", "100", within(0, 1e5), "Hz", "bed/charge", TRIBO_AT(bed_charge_rate));
  k.real("output.collision_stats_rate", "10", within(0, 1e5), "Hz", "collisions/stats",
         TRIBO_AT(collision_stats_rate));
  k.real("output.collision_window", "3.0", over(0, 1e4), "s", "moving window of collisions/stats (docs/model.md §6)",
         TRIBO_AT(collision_window));
  k.real("output.tf_rate", "100", within(0, 1e4), "Hz", "rig -> plate transform on /tf (nodes only)",
         TRIBO_AT(tf_rate));
  k.word("output.compression", "none", {"none", "lz4"}, "compression of the bag", TRIBO_AT(compress_lz4));
  k.real("run.duration", "20", within(0, 1e6), "s", "sim time of vibration after settling", TRIBO_AT(duration));
}

// config/charging.yaml: charge exchange at contacts (docs/model.md §5) and the field (§4)
void charging_keys(SchemaBuilder& k) {
  k.flag("enabled", "true", "charge exchange at contacts; without a charging file the tools run mechanics only",
         TRIBO_AT(charging.enabled));
  k.real("tunnelling_distance", TRIBO_TEXT_OF(TRIBO_CALIBRATED_TUNNELLING_DISTANCE), over(0, 1e-4), "m", "tunnelling distance δc, as calibrated (docs/model.md §7)",
         TRIBO_AT(charging.tunnelling_distance));
  k.real("relaxation_fraction", TRIBO_TEXT_OF(TRIBO_CALIBRATED_RELAXATION_FRACTION), within(0, 1), "per µs",
         "K_r, the fraction of the charge difference relaxed per 1 µs, as calibrated",
         TRIBO_AT(charging.relaxation_fraction));
  k.real("initial_charge", "0", within(-1e-9, 1e-9), "C", "q0, every bead's charge at t = 0",
         TRIBO_AT(charging.initial_charge));
  k.real("work_function_bead", "4.40", kWorkFunction, "eV", "glass; replaces rig.yaml's bead.work_function",
         TRIBO_AT(bead_material.work_function));
  k.real("work_function_box", "4.90", kWorkFunction, "eV", "polypropylene; replaces rig.yaml's box.work_function",
         TRIBO_AT(box_material.work_function));
  k.heading("the field of the bead charges (docs/model.md §4; the production path meets its bound, see README)")
      .flag("reference_field", "false", "the direct all-pairs sum every step (the reference path, slow)",
            TRIBO_AT(charging.field.reference));
  k.integer("field_threads", "2", 1, 2, "", "threads of the production path's sums", TRIBO_AT(charging.field.threads));
  k.integer("field_thread_beads", "2000", 2, 1e8, "beads",
            "beds of fewer beads sum on one thread whatever field_threads says (the hand-over to the second "
            "costs more than half a sum there; the same field either way)",
            TRIBO_AT(charging.field.thread_beads));
  k.integer("field_refresh_interval", "30", 1, 10000, "steps",
            "steps between sums of the field (its near part in a split bed)", TRIBO_AT(charging.field.refresh_interval));
  k.real("field_motion_tolerance", "2.0e-7", within(0, 1e-3), "m",
         "refresh early once the beads' RMS misfit against the field's extrapolation exceeds it, the block "
         "stepper's interval ending there (0: never)",
         TRIBO_AT(charging.field.motion_tolerance));
  k.real("field_charge_tolerance", "1.0e-4", within(0, 1), "",
         "a bead's charge change is added to the field exactly once above this × mean |q| (0: every change)",
         TRIBO_AT(charging.field.charge_tolerance));
  k.integer("field_rebase_beads", "0", 0, 64, "beads",
            "an early refresh moved on by at most this many beads puts them alone on new lines, O(N) each, "
            "instead of the all-pairs sum (0: always the sum; unsplit fields)",
            TRIBO_AT(charging.field.rebase_beads));
  k.integer("field_split_beads", "2000", 2, 1e8, "beads",
            "beds of at least this many beads split the field into near and far parts",
            TRIBO_AT(charging.field.split_beads));
  k.real("field_near_radius", "6.0e-3", within(0, 1), "m",
         "pairs beyond it are far only, within half of it near only (0: no split)",
         TRIBO_AT(charging.field.near_radius));
  k.integer("field_far_interval", "600", 1, 1e6, "steps", "steps between all-pairs sums of the far part",
            TRIBO_AT(charging.field.far_interval));
  k.real("field_far_motion_tolerance", "1.0e-6", within(0, 1e-2), "m", "as field_motion_tolerance, for the far part",
         TRIBO_AT(charging.field.far_motion_tolerance));
  k.heading("optional fields (docs/model.md §4), off by default; both act on the beads and at the contacts")
      .flag("plate_field", "false", "the plate's accumulated charge as a uniform disc at the plate",
            TRIBO_AT(charging.plate_field));
  k.vector3("external_field", "[0, 0, 0]", within(-1e8, 1e8), "V/m", "uniform external field",
            TRIBO_AT(charging.external_field));
}

#undef TRIBO_AT

std::vector<ConfigKey> make_schema() {
  SchemaBuilder rig(ConfigFile::rig), charging(ConfigFile::charging);
  rig_keys(rig);
  charging_keys(charging);
  std::vector<ConfigKey> all = std::move(rig.keys);
  for (ConfigKey& k : charging.keys) all.push_back(std::move(k));
  return all;
}

}  // namespace

const std::vector<ConfigKey>& config_schema() {
  static const std::vector<ConfigKey> schema = make_schema();
  return schema;
}

const ConfigKey* find_config_key(ConfigFile file, const std::string& path) {
  for (const ConfigKey& k : config_schema())
    if (k.file == file && k.path == path) return &k;
  return nullptr;
}

const std::vector<ConfigSection>& config_sections() {
  static const std::vector<ConfigSection> sections{
      {ConfigFile::rig, "bead", "glass beads"},
      {ConfigFile::rig, "box", "polypropylene cup: plate, side wall, optional lid, all moving with the shaker"},
      {ConfigFile::rig, "contacts.bead_bead", "glass–glass"},
      {ConfigFile::rig, "contacts.bead_box", "glass–PP"},
      {ConfigFile::rig, "shaker", "the drive from t = 0"},
      {ConfigFile::rig, "shaker.envelope", "mini-shaker hardware limits (docs/rig.md)"},
      {ConfigFile::rig, "electrometer",
       "Faraday cup + electrometer (docs/rig.md); all errors zero: reads the true charge"},
      {ConfigFile::rig, "output", "rates in Hz of sim time (0 = not written)"},
  };
  return sections;
}

std::string config_file_header(ConfigFile file) {
  if (file == ConfigFile::rig)
    return "# The rig (docs/model.md §1–3, docs/rig.md). SI units throughout; every key is checked on load, and an "
           "unknown\n# key, a wrong type or an out-of-range value stops the program with a message naming it.\n";
  // tribo_calibrate --write puts its result into core/calibrated.h and this line into the file
  return "# calibrated: " TRIBO_CALIBRATION_NOTE "\n"
         "# Charge exchange at contacts (docs/model.md §5) and the field (§4), as calibrated (docs/model.md §7). "
         "Every key is\n# checked on load. `--set charging.KEY=VALUE` on the tools overrides one.\n";
}

namespace {

bool is_bool(const YAML::Node& v) {
  bool b;
  return YAML::convert<bool>::decode(v, b);
}

[[noreturn]] void refuse(const std::string& file, const std::string& key, const std::string& value,
                         const std::string& why) {
  throw ConfigError(file + ": " + key + (value.empty() ? "" : " = " + value) + " " + why);
}

}  // namespace

KeyValue parse_key(const ConfigKey& key, const YAML::Node& v, const std::string& file) {
  const std::string& name = key.path;
  switch (key.type) {
    case KeyType::real: {
      const std::string allowed = key.range.allowed(key.unit);
      double x;
      if (!v.IsScalar() || !YAML::convert<double>::decode(v, x) || is_bool(v))
        refuse(file, name, v.IsScalar() ? v.Scalar() : "", "is not a number; allowed: " + allowed);
      if (!key.range.contains(x)) refuse(file, name, config_number(x), "is out of range; allowed: " + allowed);
      return x;
    }
    case KeyType::integer: {
      const std::string allowed = whole_number(key.range.min) + " to " + whole_number(key.range.max);
      long long x;
      if (!v.IsScalar() || !YAML::convert<long long>::decode(v, x) || is_bool(v))
        refuse(file, name, v.IsScalar() ? v.Scalar() : "", "is not a whole number; allowed: " + allowed);
      if (x < key.range.min || x > key.range.max)
        refuse(file, name, std::to_string(x), "is out of range; allowed: " + allowed);
      return x;
    }
    case KeyType::flag: {
      bool b;
      if (!v.IsScalar() || !YAML::convert<bool>::decode(v, b))
        refuse(file, name, v.IsScalar() ? v.Scalar() : "", "is not true or false");
      return b;
    }
    case KeyType::word: {
      std::string all;
      for (const std::string& w : key.words) all += (all.empty() ? "" : ", ") + w;
      if (v.IsScalar())
        for (const std::string& w : key.words)
          if (v.Scalar() == w) return w;
      refuse(file, name, v.IsScalar() ? v.Scalar() : "(not a word)", "is not allowed; allowed: " + all);
    }
    case KeyType::vector3: {
      const std::string allowed = key.range.allowed(key.unit);
      std::array<double, 3> x{};
      bool ok = v.IsSequence() && v.size() == 3;
      for (std::size_t k = 0; ok && k < 3; ++k)
        ok = v[k].IsScalar() && YAML::convert<double>::decode(v[k], x[k]) && !is_bool(v[k]);
      if (!ok)
        refuse(file, name, YAML::Dump(v), "is not a list of three numbers [x, y, z]; each allowed: " + allowed);
      for (double c : x)
        if (!key.range.contains(c))
          refuse(file, name, config_number(c), "is out of range; each component allowed: " + allowed);
      return x;
    }
  }
  throw ConfigError(file + ": " + name + " has no type");
}

KeyValue default_value(const ConfigKey& key) {
  return parse_key(key, YAML::Load(key.default_text), std::string("the schema's default for ") + config_file_name(key.file));
}

std::string key_value_text(const KeyValue& value) {
  struct {
    std::string operator()(double x) const {
      std::ostringstream s;
      s.precision(17);
      s << x;
      return s.str();
    }
    std::string operator()(long long x) const { return std::to_string(x); }
    std::string operator()(bool x) const { return x ? "true" : "false"; }
    std::string operator()(const std::string& x) const { return x; }
    std::string operator()(const std::array<double, 3>& x) const {
      return "[" + (*this)(x[0]) + ", " + (*this)(x[1]) + ", " + (*this)(x[2]) + "]";
    }
  } text;
  return std::visit(text, value);
}

}  // namespace tribo
