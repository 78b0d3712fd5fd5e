#include "core/dem.h"

#include <algorithm>
#include <cmath>

namespace tribo {

void WallSlots::resize(std::size_t n) {
  for (int w = 0; w < kWallCount; ++w)
    for (auto* v : {&xi_x[w], &xi_y[w], &xi_z[w], &contact_area[w]}) v->resize(n, 0.0);
}

DemSystem::DemSystem(const RigConfig& c)
    : bead_bead_(make_contact_constants(c.bead_material, c.bead_material, c.bead_bead)),
      bead_wall_(make_contact_constants(c.bead_material, c.box_material, c.bead_box)),
      dt_(c.time_step),
      gravity_(c.gravity),
      skin_(c.neighbour_skin),
      bead_density_(c.bead_material.density),
      max_radius_(c.bead_radius()) {
  box_.radius = c.box_radius;
  box_.lid_enabled = c.lid_enabled;
  box_.lid_height = c.lid_height;
  neighbours_.configure(c.bead_radius(), skin_, box_.radius);
  plate_ = shaker_.at(time_);
}

void DemSystem::add_bead(double x, double y, double z, double radius) {
  beads_.add(x, y, z, radius, bead_density_);
  max_radius_ = std::max(max_radius_, radius);
  forces_current_ = false;
  lists_current_ = false;
}

void DemSystem::reset_contacts() {
  wall_slots_ = WallSlots();
  wall_slots_.resize(beads_.size());
  neighbours_ = NeighbourList();
  neighbours_.configure(max_radius_, skin_, box_.radius);
  neighbours_.rebuild(beads_);
  lists_current_ = true;
  forces_current_ = false;
}

void DemSystem::set_time(double t) {
  time_ = t;
  plate_ = shaker_.at(time_);
  forces_current_ = false;
}

void DemSystem::step() {
  const std::size_t n = beads_.size();
  if (!lists_current_) reset_contacts();
  if (!forces_current_) {
    plate_ = shaker_.at(time_);  // the drive may have changed since the last step
    compute_forces();
  }
  const double h = dt_, half = 0.5 * dt_;
  double* x = beads_.x.data(); double* y = beads_.y.data(); double* z = beads_.z.data();
  double* vx = beads_.vx.data(); double* vy = beads_.vy.data(); double* vz = beads_.vz.data();
  double* wx = beads_.wx.data(); double* wy = beads_.wy.data(); double* wz = beads_.wz.data();
  const double* fx = beads_.fx.data(); const double* fy = beads_.fy.data(); const double* fz = beads_.fz.data();
  const double* tx = beads_.tx.data(); const double* ty = beads_.ty.data(); const double* tz = beads_.tz.data();
  const double* im = beads_.inv_mass.data(); const double* ii = beads_.inv_inertia.data();

  // half kick, drift
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += half * fx[i] * im[i];
    vy[i] += half * fy[i] * im[i];
    vz[i] += half * fz[i] * im[i];
    wx[i] += half * tx[i] * ii[i];
    wy[i] += half * ty[i] * ii[i];
    wz[i] += half * tz[i] * ii[i];
    x[i] += h * vx[i];
    y[i] += h * vy[i];
    z[i] += h * vz[i];
  }
  ++steps_;
  time_ += h;
  plate_ = shaker_.at(time_);
  neighbours_.update(beads_);
  compute_forces();
  // second half kick
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += half * fx[i] * im[i];
    vy[i] += half * fy[i] * im[i];
    vz[i] += half * fz[i] * im[i];
    wx[i] += half * tx[i] * ii[i];
    wy[i] += half * ty[i] * ii[i];
    wz[i] += half * tz[i] * ii[i];
  }
}

void DemSystem::compute_forces() {
  const std::size_t n = beads_.size();
  double* fz = beads_.fz.data();
  const double* m = beads_.mass.data();
  std::fill(beads_.fx.begin(), beads_.fx.end(), 0.0);
  std::fill(beads_.fy.begin(), beads_.fy.end(), 0.0);
  for (std::size_t i = 0; i < n; ++i) fz[i] = -m[i] * gravity_;
  std::fill(beads_.tx.begin(), beads_.tx.end(), 0.0);
  std::fill(beads_.ty.begin(), beads_.ty.end(), 0.0);
  std::fill(beads_.tz.begin(), beads_.tz.end(), 0.0);
  pair_forces();
  wall_forces();
  forces_current_ = true;
}

void DemSystem::pair_forces() {
  const int n = static_cast<int>(beads_.size());
  const double* x = beads_.x.data(); const double* y = beads_.y.data(); const double* z = beads_.z.data();
  const double* vx = beads_.vx.data(); const double* vy = beads_.vy.data(); const double* vz = beads_.vz.data();
  const double* wx = beads_.wx.data(); const double* wy = beads_.wy.data(); const double* wz = beads_.wz.data();
  const double* rad = beads_.radius.data(); const double* m = beads_.mass.data();
  double* fx = beads_.fx.data(); double* fy = beads_.fy.data(); double* fz = beads_.fz.data();
  double* tx = beads_.tx.data(); double* ty = beads_.ty.data(); double* tz = beads_.tz.data();
  const int* first = neighbours_.first.data();
  const int* nbr = neighbours_.neighbour.data();
  PairSlots& s = neighbours_.slots;
  double* xi_x = s.xi_x.data(); double* xi_y = s.xi_y.data(); double* xi_z = s.xi_z.data();
  double* area = s.contact_area.data();

  for (int i = 0; i < n; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i], ri = rad[i];
    for (int k = first[i]; k < first[i + 1]; ++k) {
      const int j = nbr[k];
      const double dx = x[j] - xi, dy = y[j] - yi, dz = z[j] - zi;
      const double contact = ri + rad[j];
      const double dist2 = dx * dx + dy * dy + dz * dz;
      if (dist2 >= contact * contact) {
        if (area[k] != 0) {  // the episode ends: forget the spring
          xi_x[k] = xi_y[k] = xi_z[k] = 0;
          area[k] = 0;
        }
        continue;
      }
      const double dist = std::sqrt(dist2);
      const double overlap = contact - dist;
      const double inv = 1.0 / dist;
      const double nx = dx * inv, ny = dy * inv, nz = dz * inv;  // from i toward j
      // relative velocity of the contact point, i against j
      const double rwx = ri * wx[i] + rad[j] * wx[j];
      const double rwy = ri * wy[i] + rad[j] * wy[j];
      const double rwz = ri * wz[i] + rad[j] * wz[j];
      const double rvx = vx[i] - vx[j] + (rwy * nz - rwz * ny);
      const double rvy = vy[i] - vy[j] + (rwz * nx - rwx * nz);
      const double rvz = vz[i] - vz[j] + (rwx * ny - rwy * nx);
      const double radius_eff = ri * rad[j] / contact;
      const double mass_eff = m[i] * m[j] / (m[i] + m[j]);
      const ContactForce f = hertz_mindlin(overlap, nx, ny, nz, rvx, rvy, rvz, radius_eff, mass_eff,
                                           bead_bead_, dt_, xi_x[k], xi_y[k], xi_z[k]);
      // contact area for charge transfer, S = π R* δ with R* = 2 R_eff (MODEL.md §5)
      area[k] = M_PI * 2 * radius_eff * overlap;
      fx[i] += f.fx; fy[i] += f.fy; fz[i] += f.fz;
      fx[j] -= f.fx; fy[j] -= f.fy; fz[j] -= f.fz;
      // torque = (R n̂) × F_t, the same sense on both beads
      const double cx = ny * f.tz - nz * f.ty, cy = nz * f.tx - nx * f.tz, cz = nx * f.ty - ny * f.tx;
      tx[i] += ri * cx; ty[i] += ri * cy; tz[i] += ri * cz;
      tx[j] += rad[j] * cx; ty[j] += rad[j] * cy; tz[j] += rad[j] * cz;
    }
  }
}

void DemSystem::wall_forces() {
  const int n = static_cast<int>(beads_.size());
  const double* x = beads_.x.data(); const double* y = beads_.y.data(); const double* z = beads_.z.data();
  const double* vx = beads_.vx.data(); const double* vy = beads_.vy.data(); const double* vz = beads_.vz.data();
  const double* wx = beads_.wx.data(); const double* wy = beads_.wy.data(); const double* wz = beads_.wz.data();
  const double* rad = beads_.radius.data(); const double* m = beads_.mass.data();
  double* fx = beads_.fx.data(); double* fy = beads_.fy.data(); double* fz = beads_.fz.data();
  double* tx = beads_.tx.data(); double* ty = beads_.ty.data(); double* tz = beads_.tz.data();
  const double zp = plate_.displacement, vp = plate_.velocity;
  const double lid_z = zp + box_.lid_height;

  for (int i = 0; i < n; ++i) {
    const double ri = rad[i];
    // the three walls, each a plane locally: overlap and normal toward the wall
    double overlap[kWallCount], wnx[kWallCount], wny[kWallCount], wnz[kWallCount];
    overlap[kPlate] = ri - (z[i] - zp);
    wnx[kPlate] = 0; wny[kPlate] = 0; wnz[kPlate] = -1;
    const double r2 = x[i] * x[i] + y[i] * y[i];
    const double reach = box_.radius - ri;
    if (r2 > reach * reach) {
      const double r = std::sqrt(r2);
      overlap[kSideWall] = r + ri - box_.radius;
      wnx[kSideWall] = x[i] / r; wny[kSideWall] = y[i] / r; wnz[kSideWall] = 0;
    } else {
      overlap[kSideWall] = -1;
    }
    overlap[kLid] = box_.lid_enabled ? z[i] + ri - lid_z : -1;
    wnx[kLid] = 0; wny[kLid] = 0; wnz[kLid] = 1;

    for (int w = 0; w < kWallCount; ++w) {
      double& area = wall_slots_.contact_area[w][i];
      if (overlap[w] <= 0) {
        if (area != 0) {
          wall_slots_.xi_x[w][i] = wall_slots_.xi_y[w][i] = wall_slots_.xi_z[w][i] = 0;
          area = 0;
        }
        continue;
      }
      const double nx = wnx[w], ny = wny[w], nz = wnz[w];
      // contact point velocity of the bead against the wall (which moves with the plate along z)
      const double rwx = ri * wx[i], rwy = ri * wy[i], rwz = ri * wz[i];
      const double rvx = vx[i] + (rwy * nz - rwz * ny);
      const double rvy = vy[i] + (rwz * nx - rwx * nz);
      const double rvz = vz[i] - vp + (rwx * ny - rwy * nx);
      const ContactForce f =
          hertz_mindlin(overlap[w], nx, ny, nz, rvx, rvy, rvz, ri, m[i], bead_wall_, dt_,
                        wall_slots_.xi_x[w][i], wall_slots_.xi_y[w][i], wall_slots_.xi_z[w][i]);
      area = M_PI * 2 * ri * overlap[w];
      fx[i] += f.fx; fy[i] += f.fy; fz[i] += f.fz;
      tx[i] += ri * (ny * f.tz - nz * f.ty);
      ty[i] += ri * (nz * f.tx - nx * f.tz);
      tz[i] += ri * (nx * f.ty - ny * f.tx);
    }
  }
}

double DemSystem::kinetic_energy() const {
  double e = 0;
  for (std::size_t i = 0; i < beads_.size(); ++i) {
    const double v2 = beads_.vx[i] * beads_.vx[i] + beads_.vy[i] * beads_.vy[i] + beads_.vz[i] * beads_.vz[i];
    const double w2 = beads_.wx[i] * beads_.wx[i] + beads_.wy[i] * beads_.wy[i] + beads_.wz[i] * beads_.wz[i];
    e += 0.5 * beads_.mass[i] * v2 + 0.5 * w2 / beads_.inv_inertia[i];
  }
  return e;
}

double DemSystem::potential_energy() const {
  double e = 0;
  for (std::size_t i = 0; i < beads_.size(); ++i) e += beads_.mass[i] * gravity_ * beads_.z[i];
  return e;
}

double DemSystem::rms_speed() const {
  if (beads_.size() == 0) return 0;
  double s = 0;
  for (std::size_t i = 0; i < beads_.size(); ++i)
    s += beads_.vx[i] * beads_.vx[i] + beads_.vy[i] * beads_.vy[i] + beads_.vz[i] * beads_.vz[i];
  return std::sqrt(s / beads_.size());
}

}  // namespace tribo
