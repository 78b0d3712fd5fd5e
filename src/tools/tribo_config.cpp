// tribo_config: writes what is generated from the configuration's schema (core/config_schema.h) to
// stdout: config/rig.yaml, config/charging.yaml, the table of docs/configuration.md, the key listing.
// scripts/generate_config_docs puts them in place; ConfigSchemaTest fails while a committed one is stale.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/config_schema.h"
#include "tools/cli.h"

namespace {

const char* kUsage =
    "usage: tribo_config --yaml rig|charging | --markdown | --markdown-in FILE | --help-config | --help\n"
    "  --yaml rig|charging  config/rig.yaml or config/charging.yaml: every key at its default, commented\n"
    "  --markdown           the tables of docs/configuration.md, with their marker comments\n"
    "  --markdown-in FILE   FILE (docs/configuration.md) with the part between the markers regenerated\n"
    "  --help-config        every key: type, default, unit, allowed values, meaning (as tribo_run --help-config)\n";

}  // namespace

int main(int argc, char** argv) {
  tribo::cli::Args args(argc, argv, "tribo_config", kUsage);
  if (!args.next()) args.refuse("which text? (one option)");
  const std::string arg = args.option();
  std::string out;
  if (arg == "--help" || arg == "-h") out = kUsage;
  else if (arg == "--help-config") out = tribo::config_help();
  else if (arg == "--markdown") out = tribo::config_markdown();
  else if (arg == "--yaml") {
    const std::string file = args.value();
    if (file != "rig" && file != "charging") args.refuse("--yaml " + file + ": allowed: rig, charging");
    out = tribo::config_yaml(file == "rig" ? tribo::ConfigFile::rig : tribo::ConfigFile::charging);
  } else if (arg == "--markdown-in") {
    const std::string path = args.value();
    std::ifstream in(path);
    if (!in) args.refuse("cannot read " + path);
    std::ostringstream document;
    document << in.rdbuf();
    try {
      out = tribo::with_generated_block(document.str(), tribo::config_markdown());
    } catch (const std::runtime_error& e) {
      args.refuse(path + ": " + e.what());
    }
  } else {
    args.refuse("unknown option " + arg);
  }
  if (args.next()) args.refuse("one option at a time; " + args.option() + " is one too many");
  std::fputs(out.c_str(), stdout);
  return 0;
}
