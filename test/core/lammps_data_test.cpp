// LAMMPS data files: what the writer writes, the reader reads back exactly; a bad line is named.
#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>

#include "core/lammps_data.h"

namespace tribo {
namespace {

TEST(LammpsDataTest, WrittenBedReadsBackBitForBit) {
  Beads b;
  b.add(0.0123456789012345, -0.0098765432109876, 0.00100000000000001, 1e-3, 2500);
  b.add(-0.02, 0.015, 0.0031, 1.1e-3, 2500);
  b.vx[1] = -0.123456789;
  b.wz[0] = 314.159265358979;
  std::stringstream file;
  write_lammps_data(file, "two beads", b, 2500, 0.026, -0.005, 0.3);
  const std::vector<DataFileBead> back = read_lammps_data(file, "memory");
  ASSERT_EQ(back.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back[i].id, long(i + 1));
    EXPECT_EQ(back[i].diameter, 2 * b.radius[i]);
    EXPECT_EQ(back[i].density, 2500);
    EXPECT_EQ(back[i].x, b.x[i]);
    EXPECT_EQ(back[i].y, b.y[i]);
    EXPECT_EQ(back[i].z, b.z[i]);
    EXPECT_EQ(back[i].vx, b.vx[i]);
    EXPECT_EQ(back[i].wz, b.wz[i]);
  }
}

TEST(LammpsDataTest, MalformedLinesAreRefusedWithTheirLineNumber) {
  auto message = [](const std::string& text) {
    std::istringstream in(text);
    try {
      read_lammps_data(in, "bed.data");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(message("x\n\n1 atoms\n\nAtoms\n\n1 1 0.002 2500 0 0\n"),
            "bed.data:7: an Atoms line needs: id type diameter density x y z");
  EXPECT_EQ(message("x\n\nAtoms\n\n2 1 0.002 2500 0 0 0\n"), "bed.data:5: atom ids must run 1, 2, 3 … in order");
  EXPECT_EQ(message("x\n\nAtoms\n\n1 1 0.002 2500 0 0 0\n\nVelocities\n\n3 0 0 0 0 0 0\n"),
            "bed.data:9: a velocity for an atom that is not listed");
  EXPECT_EQ(message("just a title\n"), "bed.data: no Atoms section with beads");
}

}  // namespace
}  // namespace tribo
