// The configuration's schema: one row per key of config/rig.yaml and config/charging.yaml with its
// type, default, range, unit, meaning and where RigConfig keeps it. The loader (config.cpp) checks and
// assigns every key through these rows; the files themselves, `tribo_run --help-config` and the table
// of docs/configuration.md are generated from them (config_text.cpp; tribo_config,
// scripts/generate_config_docs), so that a range or a default is written down once.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <variant>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "core/config.h"

namespace tribo {

enum class ConfigFile { rig, charging };
const char* config_file_name(ConfigFile file);  // "config/rig.yaml", "config/charging.yaml"

// The alternatives of KeyValue, in the same order.
enum class KeyType { real, integer, flag, word, vector3 };
using KeyValue = std::variant<double, long long, bool, std::string, std::array<double, 3>>;

// Allowed values of a real or an integer key, or of each component of a vector3 key.
struct KeyRange {
  double min = 0, max = 0;
  bool min_open = false, max_open = false;
  bool contains(double v) const;
  std::string allowed(const std::string& unit) const;  // "0 kg < value <= 1 kg", as the loader's messages say
  std::string interval() const;                        // "(0, 1]", as the generated files say
};

struct ConfigKey {
  std::string path;          // in its file, as the YAML nests it: "contacts.bead_box.restitution"
  ConfigFile file;
  KeyType type;
  std::string default_text;  // the default as its file writes it ("2.0e-3")
  KeyRange range;            // real, integer, vector3
  std::vector<std::string> words;  // word: the allowed values
  std::string unit;          // SI; empty for a pure number
  std::string meaning;       // one line
  std::string heading;       // a comment line before the key in its file, opening a group of keys; may be empty
  std::function<void(RigConfig&, const KeyValue&)> store;  // puts a checked value where RigConfig keeps it
  std::function<KeyValue(const RigConfig&)> stored;        // what RigConfig holds there

  // `--set`'s name of the key: charging.yaml's keys take "charging." in front
  std::string override_key() const;
  const char* type_name() const;  // "float", "int", "bool", "enum", "vector3"
  std::string range_text() const;  // "(0, 0.02]", "integer in [1, 10000]", "none or lz4", ...
};

// Every key, in the order of its file.
const std::vector<ConfigKey>& config_schema();
// The row of `path` in `file`; nullptr when there is none.
const ConfigKey* find_config_key(ConfigFile file, const std::string& path);

// A map of keys in a file ("box.lid") with the note its line carries in the file.
struct ConfigSection {
  ConfigFile file;
  std::string path, note;
};
const std::vector<ConfigSection>& config_sections();
// The comment lines at the top of a file (without the generated files' common note).
std::string config_file_header(ConfigFile file);

// `node` read as `key`'s value in `file` (the file's name for messages), checked against its type and
// range; throws ConfigError with the loader's message (file: key = value why; allowed: ...).
KeyValue parse_key(const ConfigKey& key, const YAML::Node& node, const std::string& file);
// The key's default, checked as a file's value is.
KeyValue default_value(const ConfigKey& key);
// A value as YAML writes it, e.g. "0.002", "true", "[0, 0, 1e+05]".
std::string key_value_text(const KeyValue& value);

// A number in messages and generated text: 6 significant digits ("2e-06", "1e+13").
std::string config_number(double v);

// --- generated text (config_text.cpp) --------------------------------------------------------------
// The committed config/rig.yaml or config/charging.yaml: every key with its default and a comment.
std::string config_yaml(ConfigFile file);
// The tables of docs/configuration.md, between (and with) the markers below.
std::string config_markdown();
// `tribo_run --help-config`: every key with type, default, unit, range and meaning.
std::string config_help();

constexpr const char* kGeneratedBegin = "<!-- generated: tribo_config --markdown -->";
constexpr const char* kGeneratedEnd = "<!-- end generated -->";
// `document` with the text from kGeneratedBegin to kGeneratedEnd (markers included) replaced by
// `block`; throws std::runtime_error when the markers are missing or out of order.
std::string with_generated_block(const std::string& document, const std::string& block);

}  // namespace tribo
