#include "tools/cli.h"

#include <cstdio>
#include <cstdlib>
#include <utility>

namespace tribo::cli {

Args::Args(int argc, char** argv, std::string tool, std::string usage)
    : argc_(argc), argv_(argv), tool_(std::move(tool)), usage_(std::move(usage)) {}

bool Args::next() {
  if (at_ + 1 >= argc_) return false;
  option_ = argv_[++at_];
  return true;
}

std::string Args::value() {
  if (at_ + 1 >= argc_) refuse(option_ + " needs a value");
  return argv_[++at_];
}

Override Args::override_value() {
  const std::string text = value();
  Override o;
  if (!parse_override(text, o))
    refuse(option_ + " takes KEY=VALUE with a non-empty KEY (a rig.yaml key, or charging.KEY), got '" + text + "'");
  return o;
}

void Args::refuse(const std::string& why) const {
  std::fprintf(stderr, "%s: %s\n%s", tool_.c_str(), why.c_str(), usage_.c_str());
  std::exit(2);
}

}  // namespace tribo::cli
