// The configuration's schema (core/config_schema.h) is its one source: the committed files are what it
// generates, they load to its defaults, RigConfig starts from them, and every row checks and stores
// the key it names.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include "core/config.h"
#include "core/config_schema.h"

#ifndef TRIBO_SOURCE_DIR
#define TRIBO_SOURCE_DIR "."
#endif

namespace tribo {
namespace {

const char* kRegenerate = "regenerate with scripts/generate_config_docs (after changing src/core/config_schema.cpp)";

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// "" when equal; otherwise where `committed` first differs from `generated`, line by line.
std::string first_difference(const std::string& committed, const std::string& generated) {
  if (committed == generated) return "";
  std::size_t at = 0, line = 1;
  while (at < committed.size() && at < generated.size() && committed[at] == generated[at])
    if (committed[at++] == '\n') ++line;
  auto line_at = [&](const std::string& text) {
    const std::size_t start = text.rfind('\n', at == 0 ? 0 : at - 1);
    const std::size_t from = start == std::string::npos || at == 0 ? 0 : start + 1;
    return text.substr(from, text.find('\n', from) - from);
  };
  return "line " + std::to_string(line) + ": committed '" + line_at(committed) + "', generated '" +
         line_at(generated) + "'";
}

void expect_generated(const std::string& relative_path, const std::string& generated) {
  const std::string path = std::string(TRIBO_SOURCE_DIR) + "/" + relative_path;
  const std::string committed = slurp(path);
  ASSERT_FALSE(committed.empty()) << path << " is missing or empty";
  const std::string difference = first_difference(committed, generated);
  EXPECT_EQ(difference, "") << relative_path << " is stale: it is not what the schema generates; " << kRegenerate;
}

TEST(ConfigSchemaTest, RigYamlIsWhatTheSchemaGenerates) {
  expect_generated("config/rig.yaml", config_yaml(ConfigFile::rig));
}

TEST(ConfigSchemaTest, ChargingYamlIsWhatTheSchemaGenerates) {
  expect_generated("config/charging.yaml", config_yaml(ConfigFile::charging));
}

TEST(ConfigSchemaTest, ConfigurationTableIsWhatTheSchemaGenerates) {
  const std::string document = slurp(std::string(TRIBO_SOURCE_DIR) + "/docs/configuration.md");
  std::string regenerated;
  ASSERT_NO_THROW(regenerated = with_generated_block(document, config_markdown()))
      << "docs/configuration.md has lost its markers " << kGeneratedBegin << " ... " << kGeneratedEnd;
  expect_generated("docs/configuration.md", regenerated);
}

TEST(ConfigSchemaTest, GeneratedBlockIsFoundOnlyBetweenItsMarkers) {
  EXPECT_EQ(with_generated_block(std::string("a\n") + kGeneratedBegin + "\nold\n" + kGeneratedEnd + "\nb\n", "new\n"),
            "a\nnew\nb\n");
  EXPECT_THROW(with_generated_block("no markers\n", "new\n"), std::runtime_error);
  EXPECT_THROW(with_generated_block(std::string(kGeneratedEnd) + "\n" + kGeneratedBegin + "\n", "new\n"),
               std::runtime_error);
}

TEST(ConfigSchemaTest, EveryKeyIsNamedOnceAndItsDefaultIsAllowed) {
  std::set<std::string> seen;
  for (const ConfigKey& k : config_schema()) {
    EXPECT_TRUE(seen.insert(k.override_key()).second) << k.override_key() << " has two rows";
    EXPECT_FALSE(k.meaning.empty()) << k.override_key() << " says nothing of what it means";
    EXPECT_NO_THROW(default_value(k)) << k.override_key() << "'s default " << k.default_text;
  }
  EXPECT_GT(seen.size(), 60u);
}

TEST(ConfigSchemaTest, CommittedFilesLoadToEveryDefault) {
  const std::string dir = TRIBO_SOURCE_DIR;
  const RigConfig c = load_config(dir + "/config/rig.yaml", dir + "/config/charging.yaml");
  for (const ConfigKey& k : config_schema())
    EXPECT_EQ(key_value_text(k.stored(c)), key_value_text(default_value(k)))
        << k.override_key() << ": loading " << config_file_name(k.file) << " does not give the schema's default";
}

TEST(ConfigSchemaTest, CodeDefaultsAreTheSchemaDefaults) {
  // RigConfig's initial values are what a run gets for a key no file names
  const RigConfig code{};
  for (const ConfigKey& k : config_schema()) {
    if (k.override_key() == "charging.enabled") continue;  // below
    EXPECT_EQ(key_value_text(k.stored(code)), key_value_text(default_value(k)))
        << k.override_key() << ": RigConfig's initial value (core/config.h) is not the schema's default";
  }
  // charging.yaml turns charging on; without a charging file the tools run mechanics only
  EXPECT_FALSE(code.charging.enabled);
  EXPECT_TRUE(std::get<bool>(default_value(*find_config_key(ConfigFile::charging, "enabled"))));
}

// A value of `k` that is allowed and not its default, as YAML.
std::string other_allowed_value(const ConfigKey& k) {
  const KeyValue was = default_value(k);
  const double mid = 0.5 * (k.range.min + k.range.max), low = 0.5 * (k.range.min + mid);
  switch (k.type) {
    case KeyType::real: return key_value_text(std::get<double>(was) == mid ? low : mid);
    case KeyType::integer: {
      const long long m = static_cast<long long>(mid);
      return std::to_string(std::get<long long>(was) == m ? static_cast<long long>(k.range.max) : m);
    }
    case KeyType::flag: return std::get<bool>(was) ? "false" : "true";
    case KeyType::word: return k.words.at(k.words.at(0) == std::get<std::string>(was) ? 1 : 0);
    case KeyType::vector3: {
      const std::array<double, 3>& v = std::get<std::array<double, 3>>(was);
      return key_value_text(std::array<double, 3>{v[0] == low ? mid : low, v[1] == mid ? low : mid, low});
    }
  }
  return "";
}

TEST(ConfigSchemaTest, EveryKeyIsStoredWhereItIsRead) {
  // Each key set alone changes what its row reads back and nothing else, but for the two keys of
  // charging.yaml that replace rig.yaml's work functions.
  const std::set<std::set<std::string>> shared{{"bead.work_function", "charging.work_function_bead"},
                                               {"box.work_function", "charging.work_function_box"}};
  const YAML::Node empty(YAML::NodeType::Map);
  const RigConfig before = load_config_trees(empty, "rig", empty, "charging");
  for (const ConfigKey& k : config_schema()) {
    const std::string value = other_allowed_value(k);
    RigConfig after;
    ASSERT_NO_THROW(after = load_config_trees(empty, "rig", empty, "charging", {{k.override_key(), value}}))
        << k.override_key() << " = " << value;
    EXPECT_EQ(key_value_text(k.stored(after)), key_value_text(parse_key(k, YAML::Load(value), "test")))
        << k.override_key() << " = " << value << " is not what its row reads back";
    for (const ConfigKey& other : config_schema()) {
      if (&other == &k || shared.count({k.override_key(), other.override_key()})) continue;
      EXPECT_EQ(key_value_text(other.stored(after)), key_value_text(other.stored(before)))
          << "setting " << k.override_key() << " changed " << other.override_key();
    }
  }
}

TEST(ConfigSchemaTest, EveryKeyRefusesWhatItsRangeDoesNot) {
  const YAML::Node empty(YAML::NodeType::Map);
  for (const ConfigKey& k : config_schema()) {
    std::string bad, why;
    switch (k.type) {
      case KeyType::real: bad = key_value_text(k.range.max + 1); why = "is out of range; allowed: " + k.range.allowed(k.unit); break;
      case KeyType::integer: bad = std::to_string(static_cast<long long>(k.range.max) + 1); why = "is out of range"; break;
      case KeyType::vector3: bad = "[0, 0, " + key_value_text(k.range.max * 2) + "]"; why = "is out of range"; break;
      case KeyType::flag: bad = "maybe"; why = "is not true or false"; break;
      case KeyType::word: bad = "maybe"; why = "is not allowed; allowed: "; break;
    }
    try {
      load_config_trees(empty, "rig", empty, "charging", {{k.override_key(), bad}});
      ADD_FAILURE() << k.override_key() << " = " << bad << " was accepted";
    } catch (const ConfigError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(k.path + " = "), std::string::npos) << m;
      EXPECT_NE(m.find(why), std::string::npos) << "expected '" << why << "' in: " << m;
      EXPECT_NE(m.find("with overrides"), std::string::npos) << "should name where the value came from: " << m;
    }
  }
}

TEST(ConfigSchemaTest, ListingNamesEveryKeyWithItsDefaultAndRange) {
  const std::string help = config_help();
  for (const ConfigKey& k : config_schema())
    EXPECT_NE(help.find("  " + k.override_key() + ": " + k.type_name() + ", default " + k.default_text),
              std::string::npos)
        << k.override_key();
  EXPECT_NE(help.find("contacts.bead_box.restitution: float, default 0.60, (0, 1]"), std::string::npos) << help;
}

}  // namespace
}  // namespace tribo
