// libFuzzer target: the configuration loader (a rig.yaml text, then after a line "%%" one `--set KEY=VALUE`
// per line). Its promise: any input is loaded or refused with a ConfigError; nothing else escapes, nothing
// crashes, hangs or leaks.
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "core/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t split = text.find("\n%%\n");
  const std::string rig = text.substr(0, split);
  std::vector<tribo::Override> overrides;
  if (split != std::string::npos) {
    std::istringstream lines(text.substr(split + 4));
    for (std::string line; std::getline(lines, line);) {
      tribo::Override o;
      if (tribo::parse_override(line, o)) overrides.push_back(o);
    }
  }
  YAML::Node tree;
  try {
    tree = YAML::Load(rig);
  } catch (const YAML::Exception&) {
    return 0;  // not YAML: yaml-cpp's to refuse, before our loader
  }
  try {
    const tribo::RigConfig config = tribo::load_config_trees(tree, "fuzz.yaml", YAML::Node(), "", overrides);
    (void)tribo::validate(config);
  } catch (const tribo::ConfigError&) {
  }
  return 0;
}
