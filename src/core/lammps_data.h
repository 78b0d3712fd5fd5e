// LAMMPS data files (atom_style sphere), the format in which a bed passes between our core and the peer:
// Atoms "id type diameter density x y z" and Velocities "id vx vy vz wx wy wz", rig frame, SI units.
// The writer and its reader live together so that they cannot drift apart.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "core/beads.h"

namespace tribo {

struct DataFileBead {
  long id = 0;
  double diameter = 0, density = 0;           // m, kg/m³
  double x = 0, y = 0, z = 0;                 // m
  double vx = 0, vy = 0, vz = 0;              // m/s
  double wx = 0, wy = 0, wz = 0;              // rad/s
};

// The beads of one density, in a box [−half_width, half_width]² × [z_low, z_high] (m), every number with
// 17 significant digits (exact for doubles). `title` is the first line.
void write_lammps_data(std::ostream& out, const std::string& title, const Beads& beads, double density,
                       double half_width, double z_low, double z_high);

// The Atoms and Velocities sections (ids 1, 2, 3 … in order); throws std::runtime_error naming `name`,
// the line and what is wrong.
std::vector<DataFileBead> read_lammps_data(std::istream& in, const std::string& name);
std::vector<DataFileBead> read_lammps_data(const std::string& path);

}  // namespace tribo
