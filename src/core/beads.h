// The beads as structure of arrays: the hot loops read one quantity at a time.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

namespace tribo {

// V = (4/3) π R³, m³, and m = ρ V, kg: the one formula the beads, the configuration and the bed use.
inline double sphere_volume(double radius) { return 4.0 / 3.0 * M_PI * radius * radius * radius; }
inline double sphere_mass(double density, double radius) {
  return density * 4.0 / 3.0 * M_PI * radius * radius * radius;  // this order: bit for bit as always
}

struct Beads {
  std::vector<double> x, y, z;     // position, m (rig frame: plate's mean position, z up)
  std::vector<double> vx, vy, vz;  // velocity, m/s
  std::vector<double> wx, wy, wz;  // angular velocity, rad/s
  std::vector<double> fx, fy, fz;  // force, N
  std::vector<double> tx, ty, tz;  // torque, N m
  std::vector<double> radius;      // m
  std::vector<double> mass;        // kg
  std::vector<double> inv_mass;    // 1/kg
  std::vector<double> inv_inertia; // 1/(kg m^2), solid sphere: I = (2/5) m R²
  std::vector<double> charge;      // C

  std::size_t size() const { return x.size(); }

  void add(double px, double py, double pz, double r, double density) {
    for (auto* v : {&x, &y, &z}) v->push_back(0);
    x.back() = px;
    y.back() = py;
    z.back() = pz;
    for (auto* v : {&vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &charge})
      v->push_back(0);
    const double m = sphere_mass(density, r);
    radius.push_back(r);
    mass.push_back(m);
    inv_mass.push_back(1.0 / m);
    inv_inertia.push_back(1.0 / (0.4 * m * r * r));
  }
};

}  // namespace tribo
