// The C++ tools' command lines: options one by one, an option's value, and `--set KEY=VALUE`, each
// refused with one message (the tool's name, why, its usage) and exit status 2.
#pragma once

#include <string>

#include "core/config.h"

namespace tribo::cli {

class Args {
 public:
  // `usage` is printed after a refusal; it may be empty.
  Args(int argc, char** argv, std::string tool, std::string usage);

  // Moves to the next option; false when there is none left.
  bool next();
  const std::string& option() const { return option_; }
  // The argument after the option, consumed; none: refused ("--config needs a value").
  std::string value();
  // value() as `--set`'s KEY=VALUE; without '=' or with an empty key: refused.
  Override override_value();
  // Prints "TOOL: why" and the usage to stderr, then exits with status 2.
  [[noreturn]] void refuse(const std::string& why) const;

 private:
  int argc_;
  char** argv_;
  int at_ = 0;  // argv_ index of the option
  std::string tool_, usage_, option_;
};

}  // namespace tribo::cli
