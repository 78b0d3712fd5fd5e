// libFuzzer target: the LAMMPS data-file reader. Its promise: any input is read or refused with a
// std::runtime_error naming the line; nothing else escapes, nothing crashes, hangs or leaks.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/lammps_data.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    tribo::read_lammps_data(in, "fuzz.data");
  } catch (const std::runtime_error&) {
  }
  return 0;
}
