#include "core/lammps_data.h"

#include <cctype>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace tribo {

void write_lammps_data(std::ostream& f, const std::string& title, const Beads& b, double density,
                       double half_width, double z_low, double z_high) {
  const std::streamsize precision = f.precision(17);
  f << title << "\n\n" << b.size() << " atoms\n1 atom types\n"
    << -half_width << ' ' << half_width << " xlo xhi\n"
    << -half_width << ' ' << half_width << " ylo yhi\n" << z_low << ' ' << z_high << " zlo zhi\n\nAtoms\n\n";
  for (std::size_t i = 0; i < b.size(); ++i)
    f << i + 1 << " 1 " << 2 * b.radius[i] << ' ' << density << ' ' << b.x[i] << ' ' << b.y[i] << ' ' << b.z[i]
      << '\n';
  f << "\nVelocities\n\n";
  for (std::size_t i = 0; i < b.size(); ++i)
    f << i + 1 << ' ' << b.vx[i] << ' ' << b.vy[i] << ' ' << b.vz[i] << ' ' << b.wx[i] << ' ' << b.wy[i] << ' '
      << b.wz[i] << '\n';
  f.precision(precision);
}

std::vector<DataFileBead> read_lammps_data(std::istream& in, const std::string& name) {
  std::vector<DataFileBead> beads;
  std::string line, section;
  int line_number = 0;
  auto fail = [&](const std::string& why) {
    throw std::runtime_error(name + ":" + std::to_string(line_number) + ": " + why);
  };
  while (std::getline(in, line)) {
    ++line_number;
    const std::string text = line.substr(0, line.find('#'));
    std::istringstream words(text);
    std::string first;
    if (!(words >> first)) continue;
    if (first == "Atoms" || first == "Velocities") {
      section = first;
      continue;
    }
    if (std::isalpha(static_cast<unsigned char>(first[0]))) {
      section.clear();
      continue;
    }
    if (section.empty()) continue;  // the header's counts and box
    std::istringstream row(text);
    if (section == "Atoms") {
      DataFileBead b;
      long type = 0;
      if (!(row >> b.id >> type >> b.diameter >> b.density >> b.x >> b.y >> b.z))
        fail("an Atoms line needs: id type diameter density x y z");
      if (b.id != static_cast<long>(beads.size()) + 1) fail("atom ids must run 1, 2, 3 … in order");
      beads.push_back(b);
    } else {
      long id = 0;
      double v[6];
      if (!(row >> id >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5]))
        fail("a Velocities line needs: id vx vy vz wx wy wz");
      if (id < 1 || id > static_cast<long>(beads.size())) fail("a velocity for an atom that is not listed");
      DataFileBead& b = beads[id - 1];
      b.vx = v[0]; b.vy = v[1]; b.vz = v[2]; b.wx = v[3]; b.wy = v[4]; b.wz = v[5];
    }
  }
  if (beads.empty()) throw std::runtime_error(name + ": no Atoms section with beads");
  return beads;
}

std::vector<DataFileBead> read_lammps_data(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  return read_lammps_data(in, path);
}

}  // namespace tribo
