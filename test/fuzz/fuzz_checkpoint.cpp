// libFuzzer target: the checkpoint readers, a system's (DemSystem::restore) and a run's
// (parse_run_checkpoint, then its state). Their promise: any input is restored or refused with a
// std::runtime_error naming what is wrong; nothing else escapes, nothing crashes, hangs or leaks.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/dem.h"
#include "tools/run_checkpoint.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  static const tribo::RigConfig config;
  try {
    tribo::DemSystem system(config);
    std::istringstream in(text);
    system.restore(in);
  } catch (const std::runtime_error&) {
  }
  try {
    std::string state;
    tribo::parse_run_checkpoint(text, "fuzz", state);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
