// Hertz–Mindlin contact with Tsuji damping (docs/model.md §2): the same law as LAMMPS
// `pair_style granular hertz/material … tangential mindlin … damping tsuji`.
#pragma once

#include <cmath>
#include <vector>

#include "core/contact.h"

namespace tribo {

struct Material {
  double youngs_modulus = 0;  // Pa
  double poisson_ratio = 0;
  double density = 0;         // kg/m^3
  double work_function = 0;   // eV
};

struct ContactPairProperties {
  double friction = 0;     // Coulomb coefficient μ
  double restitution = 0;  // normal restitution e
};

// What a contact law needs of a material pair; the geometry (R_eff, m_eff) comes per contact.
struct ContactConstants {
  double youngs_eff = 0;     // E_eff, Pa
  double shear_eff = 0;      // G_eff, Pa
  double damping_alpha = 0;  // α(e)
  double friction = 0;       // μ
};

// Restitution of a head-on Hertz impact with damping η_n = α sqrt(m_eff (4/3) E_eff a) and F_n ≥ 0.
// In scaled units (δ = L u, t = T s) the impact obeys u'' = −max(0, u^{3/2} + α u^{1/4} u'), so e
// depends on α alone, not on speed, size or stiffness.
double restitution_for_damping(double alpha);

// The α that gives restitution e under the clamped law above. Tsuji's polynomial (docs/model.md §2) gives
// it only when the damped force may turn attractive: with F_n ≥ 0, its α(0.6) rebounds at 0.633.
// Solving the scaled impact instead makes the configured e the one a collision produces.
double damping_for_restitution(double restitution);

inline ContactConstants make_contact_constants(const Material& a, const Material& b,
                                               const ContactPairProperties& pair) {
  ContactConstants c;
  c.youngs_eff = 1.0 / ((1 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                        (1 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
  c.shear_eff = 1.0 / (2 * (2 - a.poisson_ratio) * (1 + a.poisson_ratio) / a.youngs_modulus +
                       2 * (2 - b.poisson_ratio) * (1 + b.poisson_ratio) / b.youngs_modulus);
  c.damping_alpha = damping_for_restitution(pair.restitution);
  c.friction = pair.friction;
  return c;
}

// Hertz contact duration of a head-on impact at `impact_speed` (m/s): the standard
// t_c = 2.87 (m_eff² / (R_eff E_eff² v))^(1/5), undamped. Used to judge the time step.
inline double hertz_contact_duration(const ContactConstants& c, double radius_eff, double mass_eff,
                                     double impact_speed) {
  return 2.87 * std::pow(mass_eff * mass_eff /
                             (radius_eff * c.youngs_eff * c.youngs_eff * impact_speed),
                         0.2);
}

struct ContactForce {
  double fx = 0, fy = 0, fz = 0;  // total force on body i, N
  double tangential_x = 0, tangential_y = 0, tangential_z = 0;  // F_t, its tangential part, N (for the torques)
  double normal_force = 0;        // F_n ≥ 0, N
};

// One contact, one step. n̂ = (nx, ny, nz) is the unit normal from i toward j (or toward the wall);
// (vx, vy, vz) is the velocity of i's contact point relative to j's:
// v_i − v_j + (R_i ω_i + R_j ω_j) × n̂. xi is the tangential spring history, updated in place:
// rotated into the current tangent plane, advanced by v_t dt, rescaled on Coulomb slip.
// Written without branches (each choice a select, each square root and division of a safe operand) so
// that ContactBatch runs it in SIMD lanes; each select keeps a value as the branch did, bit for bit.
inline ContactForce hertz_mindlin(double overlap, double nx, double ny, double nz, double vx,
                                  double vy, double vz, double radius_eff, double mass_eff,
                                  const ContactConstants& c, double dt, double& xi_x, double& xi_y,
                                  double& xi_z) {
  ContactForce out;
  const double contact_radius = std::sqrt(radius_eff * overlap);
  const double normal_stiffness = (4.0 / 3.0) * c.youngs_eff * contact_radius;  // dF/dδ-like, N/m
  const double damping = c.damping_alpha * std::sqrt(mass_eff * normal_stiffness);  // η_n, kg/s

  // normal component: approach speed is positive while the bodies close in
  const double approach_speed = vx * nx + vy * ny + vz * nz;
  double normal_force = normal_stiffness * overlap + damping * approach_speed;
  normal_force = normal_force < 0 ? 0.0 : normal_force;  // no attraction

  // tangential slip velocity
  const double vtx = vx - approach_speed * nx;
  const double vty = vy - approach_speed * ny;
  const double vtz = vz - approach_speed * nz;

  // rotate the spring into the current tangent plane, keeping its length
  const double xi_norm2_old = xi_x * xi_x + xi_y * xi_y + xi_z * xi_z;
  const double xi_n = xi_x * nx + xi_y * ny + xi_z * nz;
  double sx = xi_x - xi_n * nx;
  double sy = xi_y - xi_n * ny;
  double sz = xi_z - xi_n * nz;
  const double xi_norm2_new = sx * sx + sy * sy + sz * sz;
  const bool rescale = xi_norm2_new > 0;
  const double length_scale = std::sqrt(xi_norm2_old / (rescale ? xi_norm2_new : 1.0));
  // (selects of the products, not products of a selected scale: the contraction into FMAs stays the same)
  sx = rescale ? sx * length_scale : sx;
  sy = rescale ? sy * length_scale : sy;
  sz = rescale ? sz * length_scale : sz;
  sx += vtx * dt;
  sy += vty * dt;
  sz += vtz * dt;

  const double tangential_stiffness = 8.0 * c.shear_eff * contact_radius;  // k_t, N/m
  double ftx = -tangential_stiffness * sx - damping * vtx;
  double fty = -tangential_stiffness * sy - damping * vty;
  double ftz = -tangential_stiffness * sz - damping * vtz;
  const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
  const double coulomb_limit = c.friction * normal_force;
  // Coulomb slip: cap the force and shorten the spring to match it
  const bool slip = ft2 > coulomb_limit * coulomb_limit;
  const double cap = ft2 > 0 ? coulomb_limit / std::sqrt(ft2 > 0 ? ft2 : 1.0) : 0.0;
  ftx = slip ? ftx * cap : ftx;
  fty = slip ? fty * cap : fty;
  ftz = slip ? ftz * cap : ftz;
  const bool shorten = slip && tangential_stiffness > 0;
  const double stiffness = shorten ? tangential_stiffness : 1.0;
  xi_x = shorten ? -(ftx + damping * vtx) / stiffness : sx;
  xi_y = shorten ? -(fty + damping * vty) / stiffness : sy;
  xi_z = shorten ? -(ftz + damping * vtz) / stiffness : sz;

  out.normal_force = normal_force;
  out.tangential_x = ftx;
  out.tangential_y = fty;
  out.tangential_z = ftz;
  out.fx = -normal_force * nx + ftx;
  out.fy = -normal_force * ny + fty;
  out.fz = -normal_force * nz + ftz;
  return out;
}

// The same law on a Contact (contact.h): the form the pair and the wall loops call.
inline ContactForce hertz_mindlin(const Contact& c, const ContactConstants& constants, double dt, double& xi_x,
                                  double& xi_y, double& xi_z) {
  return hertz_mindlin(c.overlap, c.nx, c.ny, c.nz, c.rvx, c.rvy, c.rvz, c.radius_eff, c.mass_eff, constants, dt,
                       xi_x, xi_y, xi_z);
}


// Many contacts of one material pair in one step, the law above in SIMD lanes: the contacts' geometry
// and spring in, their forces and new spring out, one array a quantity. The charged beds keep their beads
// pressed on the walls at every step (the 1 g bed ~80 contacts, the 8 g bed ~700), and one contact at a
// time the law is a chain of square roots and divisions, each waiting for the one before (45 ns a contact,
// perf); side by side they overlap.
struct ContactBatch {
  // in: δ (m), n̂, relative velocity of the contact point (m/s), R_eff (m), m_eff (kg), spring (m)
  std::vector<double> overlap, nx, ny, nz, vx, vy, vz, radius_eff, mass_eff, xi_x, xi_y, xi_z;
  // out: the total force on body i and its tangential part (N), F_n (N); the spring, in place
  std::vector<double> fx, fy, fz, tangential_x, tangential_y, tangential_z, normal_force;
  int size = 0;

  static constexpr int kLanes = 8;  // solve pads the batch to a multiple of this (≥ the vector width)
  void reserve(std::size_t n);  // room for n contacts (the step then allocates nothing)
  std::size_t capacity() const { return overlap.size() < kLanes ? 0 : overlap.size() - kLanes; }
  // a contact with its spring as the k-th (k < capacity(); the caller sets size once all are in)
  void set(int k, const Contact& c, double spring_x, double spring_y, double spring_z) {
    overlap[k] = c.overlap; nx[k] = c.nx; ny[k] = c.ny; nz[k] = c.nz;
    vx[k] = c.rvx; vy[k] = c.rvy; vz[k] = c.rvz;
    radius_eff[k] = c.radius_eff; mass_eff[k] = c.mass_eff;
    xi_x[k] = spring_x; xi_y[k] = spring_y; xi_z[k] = spring_z;
  }
  // the k-th as a bead's wall contact (contact.h's wall_contact), the bead of radius `bead_radius`, m
  Contact wall_contact(int k, double bead_radius) const {
    Contact c;
    c.overlap = overlap[k];
    c.nx = nx[k]; c.ny = ny[k]; c.nz = nz[k];
    c.rvx = vx[k]; c.rvy = vy[k]; c.rvz = vz[k];
    c.radius_eff = radius_eff[k];
    c.mass_eff = mass_eff[k];
    set_wall_contact_extent(c, bead_radius);
    return c;
  }
  // hertz_mindlin of every contact added: the forces and the updated springs
  void solve(const ContactConstants& constants, double dt);
  ContactForce force(int k) const {
    ContactForce f;
    f.fx = fx[k]; f.fy = fy[k]; f.fz = fz[k];
    f.tangential_x = tangential_x[k]; f.tangential_y = tangential_y[k]; f.tangential_z = tangential_z[k];
    f.normal_force = normal_force[k];
    return f;
  }
};

}  // namespace tribo
