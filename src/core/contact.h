// One contact of bead i with another body, a bead j or a wall (docs/model.md §2 and §5): the geometry
// and the relative motion that the contact law, the charge exchange and the bookkeeping all read. The pair
// loop and the wall loop each make one and hand it on, so that each quantity is computed once.
#pragma once

#include <cmath>

#include "core/beads.h"

namespace tribo {

// S = π R* δ (docs/model.md §5), m²: the contact area of radius factor R* (m) at overlap δ (m)
inline double contact_area(double area_radius, double overlap) { return M_PI * area_radius * overlap; }

struct Contact {
  double nx = 0, ny = 0, nz = 1;  // n̂, unit normal from bead i toward the other body
  double overlap = 0;             // δ, m
  double distance = 0;            // |x_j − x_i|, m (a bead pair; 0 for a wall)
  double radius_eff = 0;          // R_eff of the contact law, m
  double mass_eff = 0;            // m_eff, kg
  double area_radius = 0;         // R* of the contact area, m: 2 R_i R_j/(R_i + R_j); a wall, 2 R_i
  double to_contact = 0;          // |c − x_i| = R_i − δ/2, m: the contact point c = x_i + (R_i − δ/2) n̂
  double rvx = 0, rvy = 0, rvz = 0;  // m/s, velocity of i's contact point relative to the other body's

  // S = π R* δ (docs/model.md §5), m²
  double area() const { return contact_area(area_radius, overlap); }
  // the normal approach speed, m/s (positive while the bodies close in)
  double approach_speed() const { return rvx * nx + rvy * ny + rvz * nz; }
  // the contact point c, m
  void point(const Beads& b, int i, double& cx, double& cy, double& cz) const {
    cx = b.x[i] + to_contact * nx;
    cy = b.y[i] + to_contact * ny;
    cz = b.z[i] + to_contact * nz;
  }
};

// Bead i against bead j at centre distance `distance` (< R_i + R_j).
inline Contact bead_contact(const Beads& b, int i, int j, double dx, double dy, double dz, double distance) {
  Contact c;
  const double ri = b.radius[i], rj = b.radius[j];
  const double contact_distance = ri + rj;
  c.distance = distance;
  c.overlap = contact_distance - distance;
  const double inv = 1.0 / distance;
  c.nx = dx * inv;
  c.ny = dy * inv;
  c.nz = dz * inv;
  // v_i − v_j + (R_i ω_i + R_j ω_j) × n̂
  const double rwx = ri * b.wx[i] + rj * b.wx[j];
  const double rwy = ri * b.wy[i] + rj * b.wy[j];
  const double rwz = ri * b.wz[i] + rj * b.wz[j];
  c.rvx = b.vx[i] - b.vx[j] + (rwy * c.nz - rwz * c.ny);
  c.rvy = b.vy[i] - b.vy[j] + (rwz * c.nx - rwx * c.nz);
  c.rvz = b.vz[i] - b.vz[j] + (rwx * c.ny - rwy * c.nx);
  c.radius_eff = ri * rj / contact_distance;
  c.mass_eff = b.mass[i] * b.mass[j] / (b.mass[i] + b.mass[j]);
  c.area_radius = 2 * c.radius_eff;
  c.to_contact = ri - 0.5 * c.overlap;
  return c;
}

// The pieces of a bead's wall contact that wall_contact and DemSystem's side-wall lanes share, each product
// fused as written, so that both give the same bits:
// a bead of radius R_i at (x, y) against the side wall of radius R (m): the normal n̂ = (x, y, 0)/r toward the
// wall, and its overlap δ = r + R_i − R (m) where its centre is beyond R − R_i (`near`), else −1. Everything is
// computed for every bead, then selected: branch-free for the lanes, which test near & (reached > 0) (on the
// select's result, GCC 12 does not vectorise the loop)
struct SideWallGeometry {
  bool near;
  double reached, overlap, nx, ny;
  bool touches() const { return near & (reached > 0); }
};
inline SideWallGeometry side_wall_geometry(double x, double y, double bead_radius, double box_radius) {
  SideWallGeometry g;
  const double reach = box_radius - bead_radius, r2 = x * x + y * y;
  const double r = std::sqrt(r2), inv_r = 1.0 / r;
  g.near = r2 > reach * reach;
  g.reached = r + bead_radius - box_radius;
  g.overlap = g.near ? g.reached : -1;
  g.nx = x * inv_r;
  g.ny = y * inv_r;
  return g;
}
// |c − x_i| = R_i − δ/2 (m)
inline double wall_contact_distance(double bead_radius, double overlap) { return std::fma(-0.5, overlap, bead_radius); }
// R_eff of the law against a wall of curvature radius `wall_radius` (0: flat, R_i; else R_i R_w/(R_i + R_w)), m:
// both computed, then a select (branch-free for the lanes)
inline double wall_law_radius(double bead_radius, double wall_radius) {
  const double curved = bead_radius * wall_radius / (bead_radius + wall_radius);
  return wall_radius == 0 ? bead_radius : curved;
}
// v_i − v_wall + R_i ω_i × n̂ (m/s), the wall moving at `wall_velocity` along z. The cross product's FMAs are
// written out: which of its two products GCC fuses otherwise follows the code around the call (a change to the
// wall loop's stores flipped it for the side wall's z component, and every charged run then differed from its
// last bit on)
inline void wall_point_velocity(double bead_radius, double vx, double vy, double vz, double wx, double wy, double wz,
                                double nx, double ny, double nz, double wall_velocity, double& rvx, double& rvy,
                                double& rvz) {
  const double rwx = bead_radius * wx, rwy = bead_radius * wy, rwz = bead_radius * wz;
  rvx = vx + std::fma(rwy, nz, -(rwz * ny));
  rvy = vy + std::fma(rwz, nx, -(rwx * nz));
  rvz = vz - wall_velocity + std::fma(rwx, ny, -(rwy * nx));
}

// What a bead's wall contact takes from the bead's radius and the overlap c.overlap (m): R* = 2 R_i of the
// contact area, and |c − x_i| = R_i − δ/2. (wall_contact and the wall batch's contacts, contact_law.h)
inline void set_wall_contact_extent(Contact& c, double bead_radius) {
  c.area_radius = 2 * bead_radius;
  c.to_contact = wall_contact_distance(bead_radius, c.overlap);
}

// Bead i against a wall moving with the plate at `wall_velocity` along z: overlap δ > 0 and n̂ toward the
// wall. The wall's curvature radius in the contact law is `wall_radius` (0: flat, R_eff = R_i; a curved
// side wall, a cross-check probe: R_i R_w/(R_i + R_w)); the contact area takes R* = 2 R_i either way.
inline Contact wall_contact(const Beads& b, int i, double overlap, double nx, double ny, double nz,
                            double wall_velocity, double wall_radius) {
  Contact c;
  const double ri = b.radius[i];
  c.overlap = overlap;
  c.nx = nx;
  c.ny = ny;
  c.nz = nz;
  wall_point_velocity(ri, b.vx[i], b.vy[i], b.vz[i], b.wx[i], b.wy[i], b.wz[i], nx, ny, nz, wall_velocity, c.rvx,
                      c.rvy, c.rvz);
  c.radius_eff = wall_law_radius(ri, wall_radius);
  c.mass_eff = b.mass[i];
  set_wall_contact_extent(c, ri);
  return c;
}

// Pass 1 of the pair loop: of the listed slots (all `count` slots when kListed is false), those whose two
// beads touch now or touched at the last step (a contact area on record), into `candidates`; their number.
// The bed is mostly a gas: few of them.
template <bool kListed>
int touching_slots(const int* __restrict listed, int count, const int* __restrict owner, const int* __restrict nbr,
                   const double* __restrict x, const double* __restrict y, const double* __restrict z,
                   const double* __restrict radius, const double* __restrict area, int* __restrict candidates) {
  int found = 0;
  for (int s = 0; s < count; ++s) {
    const int k = kListed ? listed[s] : s, i = owner[k], j = nbr[k];
    const double dx = x[j] - x[i], dy = y[j] - y[i], dz = z[j] - z[i];
    const double contact = radius[i] + radius[j];
    const bool touching = dx * dx + dy * dy + dz * dz < contact * contact;
    candidates[found] = k;
    found += (touching || area[k] != 0);
  }
  return found;
}

}  // namespace tribo
