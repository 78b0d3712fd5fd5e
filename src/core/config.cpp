#include "core/config.h"

#include "core/config_schema.h"

#include <yaml-cpp/yaml.h>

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

// the cross-key checks' numbers as the key checks write them
std::string fmt(double v) { return config_number(v); }

YAML::Node read_yaml(const std::string& file) {
  try {
    return YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw ConfigError(file + ": cannot be read (missing or not readable)");
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ": is not valid YAML: " + e.what());
  }
}

// `path` lies inside the map `section` ("box.lid.height" in "box.lid", "box")
bool inside(const std::string& path, const std::string& section) {
  return section.empty() ||
         (path.size() > section.size() && path.compare(0, section.size(), section) == 0 && path[section.size()] == '.');
}

bool is_section(ConfigFile which, const std::string& path) {
  for (const ConfigKey& k : config_schema())
    if (k.file == which && inside(k.path, path)) return true;
  return false;
}

// The keys and sections allowed right under `section`, for the unknown key's message.
std::string names_under(ConfigFile which, const std::string& section) {
  std::set<std::string> names;
  for (const ConfigKey& k : config_schema())
    if (k.file == which && inside(k.path, section)) {
      const std::string rest = section.empty() ? k.path : k.path.substr(section.size() + 1);
      names.insert(rest.substr(0, rest.find('.')));
    }
  std::string all;
  for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
  return all;
}

// Reads the map `node`, section `prefix` of `which` ("" for the top level, "box.lid"), in the
// document's order: each key through its schema row, each section by itself; anything else is refused
// with the names allowed there. `file` names the tree in messages.
void read_map(const YAML::Node& node, const std::string& prefix, ConfigFile which, const std::string& file,
              RigConfig& c) {
  if (!node.IsDefined() || node.IsNull()) return;
  if (!node.IsMap()) throw ConfigError(file + ": " + (prefix.empty() ? "(top level)" : prefix) + " is not a map of keys");
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (!it->first.IsScalar())  // a list or a map as a key: YAML allows it, a configuration has no such key
      throw ConfigError(file + ": " + (prefix.empty() ? "(top level)" : prefix) + " has a key that is not a name");
    const std::string path = (prefix.empty() ? "" : prefix + ".") + it->first.Scalar();
    if (const ConfigKey* key = find_config_key(which, path))
      key->store(c, parse_key(*key, it->second, file));
    else if (is_section(which, path))
      read_map(it->second, path, which, file, c);
    else
      throw ConfigError(file + ": " + path + " is not a known key; allowed here: " + names_under(which, prefix));
  }
}

// Puts each override "a.b.c = value" into `root`, making maps as needed.
void apply_overrides(YAML::Node& root, const std::vector<const Override*>& overrides) {
  if (overrides.empty()) return;
  if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  for (const Override* o : overrides) {
    std::vector<YAML::Node> path{root};
    std::string rest = o->key, walked;
    std::size_t dot;
    // each step of the key must be a map (or not there yet): a scalar or a list in the way is the file's
    // error, named, not yaml-cpp's exception
    auto into = [&](const std::string& part) {
      if (path.back().IsDefined() && !path.back().IsNull() && !path.back().IsMap())
        throw ConfigError("command line: " + o->key + " = " + o->value + " cannot be set: " +
                          (walked.empty() ? std::string("the file's top level") : walked) + " is not a map of keys");
      walked += (walked.empty() ? "" : ".") + part;
    };
    while ((dot = rest.find('.')) != std::string::npos) {
      into(rest.substr(0, dot));
      YAML::Node next = path.back()[rest.substr(0, dot)];
      path.push_back(next);
      rest = rest.substr(dot + 1);
    }
    into(rest);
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
  read_map(root, "", ConfigFile::rig, name, c);
  c.source = name;
  if (charging.IsDefined() || !charging_overrides.empty()) {
    YAML::Node tree = charging.IsDefined() ? YAML::Clone(charging) : YAML::Node(YAML::NodeType::Map);
    std::string tree_name = charging.IsDefined() ? charging_name : "charging defaults";
    apply_overrides(tree, charging_overrides);
    if (!charging_overrides.empty()) tree_name += " with overrides";
    read_map(tree, "", ConfigFile::charging, tree_name, c);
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
    const double gamma = relative_acceleration(amplitude, frequency, gravity);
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
  if ((c.block_steps & (c.block_steps - 1)) != 0)
    throw ConfigError(c.source + ": integration.block_steps = " + std::to_string(c.block_steps) +
                      " is not a power of two; allowed: 1, 2, 4, ... 4096");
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
