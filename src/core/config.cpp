#include "core/config.h"

#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <set>
#include <sstream>

namespace tribo {

double RigConfig::bead_mass() const {
  const double r = bead_radius();
  return bead_material.density * 4.0 / 3.0 * M_PI * r * r * r;
}

int RigConfig::bead_count() const { return static_cast<int>(std::lround(bed_mass / bead_mass())); }

namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

struct Range {
  double min, max;
  bool min_open = false, max_open = false;
  const char* unit = "";
  bool contains(double v) const {
    return std::isfinite(v) && (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max);
  }
  std::string str() const {
    std::string u = *unit ? std::string(" ") + unit : "";
    return fmt(min) + u + (min_open ? " < value " : " <= value ") + (max_open ? "< " : "<= ") +
           fmt(max) + u;
  }
};
Range open_lo(double min, double max, const char* unit) { return {min, max, true, false, unit}; }
Range closed(double min, double max, const char* unit) { return {min, max, false, false, unit}; }

// One YAML map: reads the keys it knows, and on finish() refuses any it does not.
class Section {
 public:
  Section(YAML::Node node, std::string path, const std::string& file)
      : node_(node), path_(std::move(path)), file_(file) {
    if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap())
      fail(path_.empty() ? "(top level)" : path_, "", "is not a map of keys");
  }
  ~Section() noexcept(false) {
    if (std::uncaught_exceptions() == 0) finish();
  }

  Section section(const std::string& key) { return Section(take(key), join(key), file_); }

  void number(const std::string& key, double& target, Range range) {
    YAML::Node v = take(key);
    if (!v.IsDefined()) return;
    double x;
    if (!v.IsScalar() || !YAML::convert<double>::decode(v, x) || is_bool(v))
      fail(join(key), v.Scalar(), "is not a number; allowed: " + range.str());
    if (!range.contains(x)) fail(join(key), fmt(x), "is out of range; allowed: " + range.str());
    target = x;
  }
  void integer(const std::string& key, std::uint64_t& target, double min, double max) {
    YAML::Node v = take(key);
    if (!v.IsDefined()) return;
    long long x;
    if (!v.IsScalar() || !YAML::convert<long long>::decode(v, x) || is_bool(v))
      fail(join(key), v.Scalar(), "is not a whole number; allowed: " + fmt(min) + " to " + fmt(max));
    if (x < min || x > max)
      fail(join(key), std::to_string(x), "is out of range; allowed: " + fmt(min) + " to " + fmt(max));
    target = static_cast<std::uint64_t>(x);
  }
  // a list of three numbers, each in `range`
  void vector3(const std::string& key, std::array<double, 3>& target, Range range) {
    YAML::Node v = take(key);
    if (!v.IsDefined()) return;
    std::array<double, 3> x;
    bool ok = v.IsSequence() && v.size() == 3;
    for (std::size_t k = 0; ok && k < 3; ++k)
      ok = v[k].IsScalar() && YAML::convert<double>::decode(v[k], x[k]) && !is_bool(v[k]);
    if (!ok) fail(join(key), YAML::Dump(v), "is not a list of three numbers [x, y, z]; each allowed: " + range.str());
    for (double c : x)
      if (!range.contains(c)) fail(join(key), fmt(c), "is out of range; each component allowed: " + range.str());
    target = x;
  }
  void flag(const std::string& key, bool& target) {
    YAML::Node v = take(key);
    if (!v.IsDefined()) return;
    bool b;
    if (!v.IsScalar() || !YAML::convert<bool>::decode(v, b))
      fail(join(key), v.Scalar(), "is not true or false");
    target = b;
  }
  void choice(const std::string& key, std::string& target, const std::set<std::string>& allowed) {
    YAML::Node v = take(key);
    if (!v.IsDefined()) return;
    std::string all;
    for (const auto& a : allowed) all += (all.empty() ? "" : ", ") + a;
    if (!v.IsScalar() || !allowed.count(v.Scalar()))
      fail(join(key), v.IsScalar() ? v.Scalar() : "(not a word)", "is not allowed; allowed: " + all);
    target = v.Scalar();
  }

 private:
  static bool is_bool(const YAML::Node& v) {
    bool b;
    return YAML::convert<bool>::decode(v, b);
  }
  std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  YAML::Node take(const std::string& key) {
    seen_.insert(key);
    if (!node_ || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& read_only = node_;  // const lookup: a missing key stays missing
    return read_only[key];
  }
  void finish() {
    if (!node_.IsDefined() || !node_.IsMap()) return;
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      if (!seen_.count(key)) {
        std::string known;
        for (const auto& k : seen_) known += (known.empty() ? "" : ", ") + k;
        fail(join(key), "", "is not a known key; allowed here: " + known);
      }
    }
  }
  [[noreturn]] void fail(const std::string& key, const std::string& value, const std::string& why) const {
    throw ConfigError(file_ + ": " + key + (value.empty() ? "" : " = " + value) + " " + why);
  }

  YAML::Node node_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> seen_;
};

YAML::Node read_yaml(const std::string& file) {
  try {
    return YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw ConfigError(file + ": cannot be read (missing or not readable)");
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ": is not valid YAML: " + e.what());
  }
}

void read_material(Section s, Material& m) {
  s.number("youngs_modulus", m.youngs_modulus, open_lo(0, 1e13, "Pa"));
  s.number("poisson_ratio", m.poisson_ratio, closed(-0.99, 0.5, ""));
  s.number("density", m.density, open_lo(0, 3e4, "kg/m^3"));
}

void read_pair(Section s, ContactPairProperties& p) {
  s.number("friction", p.friction, closed(0, 10, ""));
  s.number("restitution", p.restitution, open_lo(0, 1, ""));
}

void read_rig(const YAML::Node& root, const std::string& file, RigConfig& c) {
  Section top(root, "", file);
  {
    Section bead = top.section("bead");
    bead.number("diameter", c.bead_diameter, open_lo(0, 0.02, "m"));
    read_material(bead.section("material"), c.bead_material);
    bead.number("work_function", c.bead_material.work_function, closed(0, 20, "eV"));
  }
  {
    Section box = top.section("box");
    box.number("inner_radius", c.box_radius, open_lo(0, 1, "m"));
    box.number("wall_height", c.wall_height, open_lo(0, 2, "m"));
    box.number("side_wall_contact_radius", c.side_wall_contact_radius, closed(-10, 0, "m"));
    read_material(box.section("material"), c.box_material);
    box.number("work_function", c.box_material.work_function, closed(0, 20, "eV"));
    Section lid = box.section("lid");
    lid.flag("enabled", c.lid_enabled);
    lid.number("height", c.lid_height, open_lo(0, 2, "m"));
  }
  {
    Section contacts = top.section("contacts");
    read_pair(contacts.section("bead_bead"), c.bead_bead);
    read_pair(contacts.section("bead_box"), c.bead_box);
  }
  top.number("gravity", c.gravity, closed(0, 100, "m/s^2"));
  {
    Section s = top.section("integration");
    s.number("time_step", c.time_step, open_lo(0, 1e-3, "s"));
    s.number("neighbour_skin", c.neighbour_skin, open_lo(0, 0.01, "m"));
    s.number("max_impact_speed", c.max_impact_speed, open_lo(0, 100, "m/s"));
  }
  {
    Section s = top.section("bed");
    s.number("mass", c.bed_mass, open_lo(0, 1, "kg"));
    s.integer("seed", c.seed, 0, 4294967295.0);
    s.number("settle_time_max", c.settle_time_max, open_lo(0, 100, "s"));
    s.number("settle_speed", c.settle_speed, open_lo(0, 1, "m/s"));
  }
  {
    Section s = top.section("shaker");
    s.flag("enabled", c.drive.enabled);
    s.number("frequency", c.drive.frequency, open_lo(0, 1e4, "Hz"));
    s.number("amplitude", c.drive.amplitude, closed(0, 0.1, "m"));
    s.number("phase", c.drive.phase, closed(-2 * M_PI, 2 * M_PI, "rad"));
    s.number("ramp_duration", c.drive.ramp_duration, closed(0, 1e4, "s"));
    Section e = s.section("envelope");
    e.number("max_amplitude", c.envelope.max_amplitude, open_lo(0, 0.1, "m"));
    e.number("min_frequency", c.envelope.min_frequency, open_lo(0, 1e4, "Hz"));
    e.number("max_frequency", c.envelope.max_frequency, open_lo(0, 1e4, "Hz"));
    e.number("max_relative_acceleration", c.envelope.max_relative_acceleration, open_lo(0, 1000, ""));
    s.number("sensor_noise", c.sensor_noise, closed(0, 1e-3, "m"));
  }
  {
    Section s = top.section("electrometer");
    ElectrometerConfig& e = c.electrometer;
    s.number("rate", e.rate, open_lo(0, 1e4, "Hz"));
    s.number("range", e.range, open_lo(0, 1, "C"));
    s.number("resolution", e.resolution, closed(0, 1e-6, "C"));
    s.number("noise", e.noise, closed(0, 1e-6, "C"));
    s.number("offset", e.offset, closed(-1e-6, 1e-6, "C"));
    s.number("drift", e.drift, closed(-1e-6, 1e-6, "C/s"));
    s.number("stale_after", e.stale_after, open_lo(0, 1e4, "s"));
  }
  {
    Section s = top.section("output");
    s.number("particle_states_rate", c.particle_states_rate, closed(0, 1e5, "Hz"));
    s.number("shaker_state_rate", c.shaker_state_rate, closed(0, 1e5, "Hz"));
    s.number("bed_charge_rate", c.bed_charge_rate, closed(0, 1e5, "Hz"));
    s.number("collision_stats_rate", c.collision_stats_rate, closed(0, 1e5, "Hz"));
    s.number("collision_window", c.collision_window, open_lo(0, 1e4, "s"));
    s.number("tf_rate", c.tf_rate, closed(0, 1e4, "Hz"));
    std::string compression = c.compress_lz4 ? "lz4" : "none";
    s.choice("compression", compression, {"none", "lz4"});
    c.compress_lz4 = compression == "lz4";
  }
  {
    Section s = top.section("run");
    s.number("duration", c.duration, closed(0, 1e6, "s"));
  }
}

// a whole-number key into an int
void integer(Section& s, const char* key, int& value, double min, double max) {
  std::uint64_t v = static_cast<std::uint64_t>(value);
  s.integer(key, v, min, max);
  value = static_cast<int>(v);
}

void read_charging(const YAML::Node& root, const std::string& file, RigConfig& c) {
  Section top(root, "", file);
  top.flag("enabled", c.charging.enabled);
  top.number("tunnelling_distance", c.charging.tunnelling_distance, open_lo(0, 1e-4, "m"));
  top.number("relaxation_fraction", c.charging.relaxation_fraction, closed(0, 1, "per 1 us step"));
  top.number("initial_charge", c.charging.initial_charge, closed(-1e-9, 1e-9, "C"));
  FieldSettings& f = c.charging.field;
  top.flag("reference_field", f.reference);
  integer(top, "field_refresh_interval", f.refresh_interval, 1, 10000);
  top.number("field_motion_tolerance", f.motion_tolerance, closed(0, 1e-3, "m"));
  top.number("field_charge_tolerance", f.charge_tolerance, closed(0, 1, ""));
  integer(top, "field_split_beads", f.split_beads, 2, 100000000);
  top.number("field_near_radius", f.near_radius, closed(0, 1, "m"));
  integer(top, "field_far_interval", f.far_interval, 1, 1000000);
  top.number("field_far_motion_tolerance", f.far_motion_tolerance, closed(0, 1e-2, "m"));
  top.flag("plate_field", c.charging.plate_field);
  top.vector3("external_field", c.charging.external_field, closed(-1e8, 1e8, "V/m"));
  integer(top, "field_threads", f.threads, 1, 2);
  top.number("work_function_bead", c.bead_material.work_function, closed(0, 20, "eV"));
  top.number("work_function_box", c.box_material.work_function, closed(0, 20, "eV"));
}

}  // namespace

namespace {

// Puts each override "a.b.c = value" into `root`, making maps as needed.
void apply_overrides(YAML::Node& root, const std::vector<const Override*>& overrides) {
  if (overrides.empty()) return;
  if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  for (const Override* o : overrides) {
    std::vector<YAML::Node> path{root};
    std::string rest = o->key;
    std::size_t dot;
    while ((dot = rest.find('.')) != std::string::npos) {
      YAML::Node next = path.back()[rest.substr(0, dot)];
      path.push_back(next);
      rest = rest.substr(dot + 1);
    }
    try {
      path.back()[rest] = YAML::Load(o->value);
    } catch (const YAML::Exception&) {
      throw ConfigError("command line: " + o->key + " = " + o->value + " is not a value");
    }
  }
}

}  // namespace

RigConfig load_config_trees(const YAML::Node& rig, const std::string& rig_name, const YAML::Node& charging,
                            const std::string& charging_name, const std::vector<Override>& overrides) {
  // "charging.KEY=VALUE" overrides the charging tree's KEY; every other key the rig tree's
  std::vector<const Override*> rig_overrides, charging_overrides;
  std::vector<Override> stripped;
  stripped.reserve(overrides.size());
  for (const Override& o : overrides) {
    if (o.key.rfind("charging.", 0) == 0) {
      stripped.push_back({o.key.substr(9), o.value});
      charging_overrides.push_back(&stripped.back());
    } else {
      rig_overrides.push_back(&o);
    }
  }
  RigConfig c;
  YAML::Node root = YAML::Clone(rig);
  std::string name = rig_name;
  apply_overrides(root, rig_overrides);
  if (!rig_overrides.empty()) name += " with overrides";
  read_rig(root, name, c);
  c.source = name;
  if (charging.IsDefined() || !charging_overrides.empty()) {
    YAML::Node tree = charging.IsDefined() ? YAML::Clone(charging) : YAML::Node(YAML::NodeType::Map);
    std::string tree_name = charging.IsDefined() ? charging_name : "charging defaults";
    apply_overrides(tree, charging_overrides);
    if (!charging_overrides.empty()) tree_name += " with overrides";
    read_charging(tree, tree_name, c);
    c.source += ", " + tree_name;
  }
  return c;
}

bool parse_override(const std::string& text, Override& out) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) return false;
  out = {text.substr(0, eq), text.substr(eq + 1)};
  return true;
}

RigConfig load_config(const std::string& rig_file, const std::string& charging_file,
                      const std::vector<Override>& overrides) {
  const YAML::Node charging =
      charging_file.empty() ? YAML::Node(YAML::NodeType::Undefined) : read_yaml(charging_file);
  return load_config_trees(read_yaml(rig_file), rig_file, charging, charging_file, overrides);
}

double shortest_contact_duration(const RigConfig& c) {
  const double radius = c.bead_radius(), mass = c.bead_mass();
  const ContactConstants bb = make_contact_constants(c.bead_material, c.bead_material, c.bead_bead);
  const ContactConstants bw = make_contact_constants(c.bead_material, c.box_material, c.bead_box);
  return std::min(hertz_contact_duration(bb, radius / 2, mass / 2, c.max_impact_speed),
                  hertz_contact_duration(bw, radius, mass, c.max_impact_speed));
}

double time_step_limit(const RigConfig& c) { return shortest_contact_duration(c) / 5.0; }

std::string envelope_violation(const ShakerEnvelope& e, double frequency, double amplitude,
                               double gravity) {
  std::ostringstream why;
  if (!std::isfinite(frequency) || !std::isfinite(amplitude))
    why << "frequency and amplitude must be finite numbers";
  else if (amplitude <= 0 || amplitude > e.max_amplitude)
    why << "amplitude " << amplitude << " m is outside 0 < A <= " << e.max_amplitude << " m";
  else if (frequency < e.min_frequency || frequency > e.max_frequency)
    why << "frequency " << frequency << " Hz is outside " << e.min_frequency
        << " <= frequency <= " << e.max_frequency << " Hz";
  else {
    const double omega = 2 * M_PI * frequency;
    const double gamma = gravity > 0 ? amplitude * omega * omega / gravity : 0.0;
    if (gamma > e.max_relative_acceleration)
      why << "relative acceleration A w^2/g = " << gamma << " exceeds "
          << e.max_relative_acceleration;
  }
  return why.str();
}

std::string validate(const RigConfig& c) {
  std::ostringstream warnings;
  const double radius = c.bead_radius();
  if (c.side_wall_contact_radius != 0 && -c.side_wall_contact_radius <= c.bead_diameter)
    throw ConfigError(c.source + ": box.side_wall_contact_radius = " + fmt(c.side_wall_contact_radius) +
                      " m is too tight for the beads; allowed: 0 (flat) or below -" + fmt(c.bead_diameter) + " m");
  if (c.bead_diameter >= c.box_radius)
    throw ConfigError(c.source + ": bead.diameter = " + fmt(c.bead_diameter) +
                      " m does not fit the box; allowed: < box.inner_radius = " + fmt(c.box_radius) + " m");
  const int n = c.bead_count();
  if (n < 1)
    throw ConfigError(c.source + ": bed.mass = " + fmt(c.bed_mass) + " kg makes no bead; allowed: >= " +
                      fmt(0.5 * c.bead_mass()) + " kg (half a bead of " + fmt(c.bead_mass()) + " kg)");
  // A settled random bed packs at about 0.6; it must sit below the lid and the side wall's top.
  const double free_radius = c.box_radius - radius;
  const double bed_height = n * c.bead_mass() / c.bead_material.density / (0.6 * M_PI * free_radius * free_radius) + radius;
  const double ceiling = c.lid_enabled ? std::min(c.lid_height, c.wall_height) : c.wall_height;
  if (bed_height > ceiling)
    throw ConfigError(c.source + ": bed.mass = " + fmt(c.bed_mass) + " kg (" + std::to_string(n) +
                      " beads) does not fit in the box: its settled height is about " + fmt(bed_height) +
                      " m, above the " + (c.lid_enabled ? "lid/wall" : "wall") + " height " + fmt(ceiling) +
                      " m; allowed: bed.mass <= " + fmt(c.bed_mass * ceiling / bed_height) + " kg");
  if (c.lid_enabled && c.lid_height <= c.bead_diameter)
    throw ConfigError(c.source + ": box.lid.height = " + fmt(c.lid_height) +
                      " m leaves no room for a bead; allowed: > bead.diameter = " + fmt(c.bead_diameter) + " m");
  const double limit = time_step_limit(c);
  if (c.time_step > limit)
    throw ConfigError(c.source + ": integration.time_step = " + fmt(c.time_step) +
                      " s is too large for the stiffest contact (Hertz contact duration " +
                      fmt(shortest_contact_duration(c)) + " s at integration.max_impact_speed = " +
                      fmt(c.max_impact_speed) + " m/s); allowed: <= " + fmt(limit) + " s");
  const double steps = shortest_contact_duration(c) / c.time_step;
  if (steps < kMinContactSteps)
    warnings << "warning: the stiffest contact lasts " << fmt(steps) << " steps at " << c.max_impact_speed
             << " m/s; below " << kMinContactSteps << " steps the restitution drifts beyond 2% of e (a smaller "
             << "integration.time_step resolves it)\n";
  if (c.drive.enabled) {
    const std::string why = envelope_violation(c.envelope, c.drive.frequency, c.drive.amplitude, c.gravity);
    if (!why.empty())
      throw ConfigError(c.source + ": shaker.amplitude = " + fmt(c.drive.amplitude) + " m, shaker.frequency = " +
                        fmt(c.drive.frequency) + " Hz is outside the shaker envelope (shaker.envelope): " + why);
  }
  if (c.envelope.min_frequency > c.envelope.max_frequency)
    throw ConfigError(c.source + ": shaker.envelope.min_frequency = " + fmt(c.envelope.min_frequency) +
                      " Hz; allowed: <= shaker.envelope.max_frequency = " + fmt(c.envelope.max_frequency) + " Hz");
  return warnings.str();
}

}  // namespace tribo
