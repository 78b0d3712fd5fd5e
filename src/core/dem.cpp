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
  charging_ = c.charging.enabled;
  reference_field_ = c.charging.field.reference;
  law_.tunnelling_distance = c.charging.tunnelling_distance;
  law_.relaxation_fraction = c.charging.relaxation_fraction;
  law_.time_step = c.time_step;
  wall_potential_ = c.box_material.work_function - c.bead_material.work_function;
  field_.configure(c.charging.field);
  applied_.configure(c.charging.plate_field, c.charging.external_field, c.box_radius);
  box_.radius = c.box_radius;
  box_.lid_enabled = c.lid_enabled;
  box_.lid_height = c.lid_height;
  box_.side_contact_radius = c.side_wall_contact_radius;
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

void DemSystem::apply_drive(const ShakerDrive& drive) {
  shaker_.apply(drive);
  plate_ = shaker_.at(time_);
}

void DemSystem::set_shaker(const ShakerMotion& motion) {
  shaker_ = motion;
  plate_ = shaker_.at(time_);
}

void DemSystem::set_time(double t) {
  time_ = t;
  plate_ = shaker_.at(time_);
  forces_current_ = false;
}

namespace {

// v += (h/2) F/m and ω += (h/2) T/I, then (drift) x += h v. Flat arrays, no aliasing: vectorised.
void kick(std::size_t n, double half, double* __restrict vx, double* __restrict vy, double* __restrict vz,
          double* __restrict wx, double* __restrict wy, double* __restrict wz, const double* __restrict fx,
          const double* __restrict fy, const double* __restrict fz, const double* __restrict tx,
          const double* __restrict ty, const double* __restrict tz, const double* __restrict inv_mass,
          const double* __restrict inv_inertia) {
  for (std::size_t i = 0; i < n; ++i) {
    const double a = half * inv_mass[i], b = half * inv_inertia[i];
    vx[i] += a * fx[i];
    vy[i] += a * fy[i];
    vz[i] += a * fz[i];
    wx[i] += b * tx[i];
    wy[i] += b * ty[i];
    wz[i] += b * tz[i];
  }
}

void drift(std::size_t n, double h, double* __restrict x, double* __restrict y, double* __restrict z,
           const double* __restrict vx, const double* __restrict vy, const double* __restrict vz) {
  for (std::size_t i = 0; i < n; ++i) {
    x[i] += h * vx[i];
    y[i] += h * vy[i];
    z[i] += h * vz[i];
  }
}

}  // namespace

void DemSystem::step() {
  const std::size_t n = beads_.size();
  if (!lists_current_) reset_contacts();
  if (!forces_current_) {
    plate_ = shaker_.at(time_);  // the drive may have changed since the last step
    compute_forces();
  }
  Beads& b = beads_;
  const double half = 0.5 * dt_;
  kick(n, half, b.vx.data(), b.vy.data(), b.vz.data(), b.wx.data(), b.wy.data(), b.wz.data(), b.fx.data(),
       b.fy.data(), b.fz.data(), b.tx.data(), b.ty.data(), b.tz.data(), b.inv_mass.data(), b.inv_inertia.data());
  drift(n, dt_, b.x.data(), b.y.data(), b.z.data(), b.vx.data(), b.vy.data(), b.vz.data());
  ++steps_;
  time_ += dt_;
  plate_ = shaker_.at(time_);
  neighbours_.update(beads_);
  compute_forces();
  kick(n, half, b.vx.data(), b.vy.data(), b.vz.data(), b.wx.data(), b.wy.data(), b.wz.data(), b.fx.data(),
       b.fy.data(), b.fz.data(), b.tx.data(), b.ty.data(), b.tz.data(), b.inv_mass.data(), b.inv_inertia.data());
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
  if (charging_) field_.update(beads_, steps_);  // field of the charges before this step's exchange
  pair_forces();
  wall_forces();
  if (charging_) coulomb_forces();
  forces_current_ = true;
}

void DemSystem::pair_forces() {
  const double* __restrict x = beads_.x.data(); const double* __restrict y = beads_.y.data();
  const double* __restrict z = beads_.z.data(); const double* __restrict rad = beads_.radius.data();
  const int* __restrict owner = neighbours_.owner.data();
  const int* __restrict nbr = neighbours_.neighbour.data();
  PairSlots& s = neighbours_.slots;
  double* __restrict area = s.contact_area.data();
  const int pairs = static_cast<int>(neighbours_.pair_count());

  // pass 1: the slots that touch now or touched at the last step (the bed is mostly a gas, so few)
  if (candidates_.size() < static_cast<std::size_t>(pairs)) candidates_.resize(pairs + pairs / 2);
  int* __restrict cand = candidates_.data();
  int count = 0;
  for (int k = 0; k < pairs; ++k) {
    const int i = owner[k], j = nbr[k];
    const double dx = x[j] - x[i], dy = y[j] - y[i], dz = z[j] - z[i];
    const double contact = rad[i] + rad[j];
    const bool touching = dx * dx + dy * dy + dz * dz < contact * contact;
    cand[count] = k;
    count += (touching || area[k] != 0);
  }

  // pass 2: the contact law on those
  const double* vx = beads_.vx.data(); const double* vy = beads_.vy.data(); const double* vz = beads_.vz.data();
  const double* wx = beads_.wx.data(); const double* wy = beads_.wy.data(); const double* wz = beads_.wz.data();
  const double* m = beads_.mass.data();
  double* fx = beads_.fx.data(); double* fy = beads_.fy.data(); double* fz = beads_.fz.data();
  double* tx = beads_.tx.data(); double* ty = beads_.ty.data(); double* tz = beads_.tz.data();
  double* xi_x = s.xi_x.data(); double* xi_y = s.xi_y.data(); double* xi_z = s.xi_z.data();
  for (int c = 0; c < count; ++c) {
    const int k = cand[c], i = owner[k], j = nbr[k];
    const double ri = rad[i];
    const double dx = x[j] - x[i], dy = y[j] - y[i], dz = z[j] - z[i];
    const double contact = ri + rad[j];
    const double dist2 = dx * dx + dy * dy + dz * dz;
    if (dist2 >= contact * contact) {  // the episode ended: forget the spring
      xi_x[k] = xi_y[k] = xi_z[k] = 0;
      area[k] = 0;
      continue;
    }
    const double area_before = area[k];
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
    // contact area for charge transfer, S = π R* δ with R* = 2 R_eff (docs/model.md §5)
    area[k] = M_PI * 2 * radius_eff * overlap;
    if (area_before == 0) {
      ++collisions_.count[kBeadBead];
      collisions_.impact_speed_sum[kBeadBead] += rvx * nx + rvy * ny + rvz * nz;
    }
    if (charging_) exchange_pair_charge(i, j, nx, ny, nz, dist, overlap, area[k] - area_before);
    fx[i] += f.fx; fy[i] += f.fy; fz[i] += f.fz;
    fx[j] -= f.fx; fy[j] -= f.fy; fz[j] -= f.fz;
    // torque = (R n̂) × F_t, the same sense on both beads
    const double cx = ny * f.tz - nz * f.ty, cy = nz * f.tx - nx * f.tz, cz = nx * f.ty - ny * f.tx;
    tx[i] += ri * cx; ty[i] += ri * cy; tz[i] += ri * cz;
    tx[j] += rad[j] * cx; ty[j] += rad[j] * cy; tz[j] += rad[j] * cz;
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

  const double* area_plate = wall_slots_.contact_area[kPlate].data();
  const double* area_side = wall_slots_.contact_area[kSideWall].data();
  const double* area_lid = wall_slots_.contact_area[kLid].data();
  const double lid_on = box_.lid_enabled ? 1.0 : 0.0;
  for (int i = 0; i < n; ++i) {
    const double ri = rad[i];
    // cheap test first: most beads are in flight, touching no wall now or at the last step
    {
      const double reach_now = box_.radius - ri;
      const bool near = (z[i] - zp < ri) | (x[i] * x[i] + y[i] * y[i] > reach_now * reach_now) |
                        (lid_on * (z[i] + ri - lid_z) > 0);
      const bool had = (area_plate[i] != 0) | (area_side[i] != 0) | (area_lid[i] != 0);
      if (!(near | had)) continue;
    }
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
      // a flat wall: R_eff = R_i; a curved side wall (a cross-check probe): R_i R_w / (R_i + R_w)
      const double rw = w == kSideWall ? box_.side_contact_radius : 0.0;
      const double radius_eff = rw == 0 ? ri : ri * rw / (ri + rw);
      const ContactForce f =
          hertz_mindlin(overlap[w], nx, ny, nz, rvx, rvy, rvz, radius_eff, m[i], bead_wall_, dt_,
                        wall_slots_.xi_x[w][i], wall_slots_.xi_y[w][i], wall_slots_.xi_z[w][i]);
      const double area_before = area;
      area = M_PI * 2 * ri * overlap[w];
      if (area_before == 0) {
        ++collisions_.count[1 + w];
        collisions_.impact_speed_sum[1 + w] += rvx * nx + rvy * ny + rvz * nz;
      }
      if (charging_) exchange_wall_charge(i, w, nx, ny, nz, overlap[w], area - area_before);
      fx[i] += f.fx; fy[i] += f.fy; fz[i] += f.fz;
      tx[i] += ri * (ny * f.tz - nz * f.ty);
      ty[i] += ri * (nz * f.tx - nx * f.tz);
      tz[i] += ri * (nx * f.ty - ny * f.tx);
    }
  }
}

// The optional applied fields at the contact point c = x_i + (R_i − δ/2) n̂, along n̂.
double DemSystem::applied_normal_at_contact(int i, double nx, double ny, double nz, double overlap) const {
  const Beads& b = beads_;
  const double reach = b.radius[i] - 0.5 * overlap;
  double ax = 0, ay = 0, az = 0;
  add_applied_field(b.x[i] + reach * nx, b.y[i] + reach * ny, b.z[i] + reach * nz, ax, ay, az);
  return ax * nx + ay * ny + az * nz;
}

// Field component along n̂ at the contact point c = x_i + (R_i − δ/2) n̂ from all charges but i and j,
// plus the optional applied fields at c.
double DemSystem::others_field_normal(int i, int j, double nx, double ny, double nz, double overlap) const {
  const Beads& b = beads_;
  const double reach = b.radius[i] - 0.5 * overlap;
  const double cx = b.x[i] + reach * nx, cy = b.y[i] + reach * ny, cz = b.z[i] + reach * nz;
  const double applied = applied_.active() ? applied_normal_at_contact(i, nx, ny, nz, overlap) : 0.0;
  if (reference_field_) {
    double ex, ey, ez;
    field_at_point(b, cx, cy, cz, i, j, ex, ey, ez);
    return ex * nx + ey * ny + ez * nz + applied;
  }
  // production: the others' field at x_i (from the field solver, minus j's own share) stands for the
  // field at c, one radius away; the two bodies in contact, which dominate, are exact below
  double e = field_.ex[i] * nx + field_.ey[i] * ny + field_.ez[i] * nz + applied;
  if (j >= 0) {
    const double dx = b.x[i] - b.x[j], dy = b.y[i] - b.y[j], dz = b.z[i] - b.z[j];
    const double r2 = dx * dx + dy * dy + dz * dz;
    e -= kCoulombConstant * b.charge[j] * (dx * nx + dy * ny + dz * nz) / (r2 * std::sqrt(r2));
  }
  return e;
}

void DemSystem::exchange_pair_charge(int i, int j, double nx, double ny, double nz, double dist, double overlap,
                                     double area_growth) {
  double* q = beads_.charge.data();
  double dq;
  if (area_growth > 0) {
    // field at c along n̂: the others, plus i (+k q_i/|c − x_i|²) and j (−k q_j/|c − x_j|²)
    const double to_i = beads_.radius[i] - 0.5 * overlap, to_j = dist - to_i;
    double field_normal;
    if (reference_field_) {
      field_normal = others_field_normal(i, j, nx, ny, nz, overlap) +
                     kCoulombConstant * (q[i] / (to_i * to_i) - q[j] / (to_j * to_j));
    } else {
      // the solver's E at x_i holds j's −k q_j n̂/dist² already: take it out, put j in at c, add i;
      // one division for all three (this runs for every loading contact at every step)
      const double inv_ij = 1.0 / (to_i * to_j * dist);
      const double inv_i = inv_ij * to_j * dist, inv_j = inv_ij * to_i * dist, inv_d = inv_ij * to_i * to_j;
      field_normal = field_.ex[i] * nx + field_.ey[i] * ny + field_.ez[i] * nz +
                     kCoulombConstant * (q[j] * (inv_d * inv_d - inv_j * inv_j) + q[i] * inv_i * inv_i);
      if (applied_.active()) field_normal += applied_normal_at_contact(i, nx, ny, nz, overlap);
    }
    dq = law_.transfer(area_growth, 0.0, field_normal);  // glass–glass: no contact potential
    collisions_.transferred[kBeadBead] += std::abs(dq);
  } else if (area_growth < 0) {
    dq = law_.relaxation(q[i], q[j]);
    collisions_.relaxed[kBeadBead] += std::abs(dq);
  } else {
    return;
  }
  q[i] += dq;
  q[j] -= dq;
}

void DemSystem::exchange_wall_charge(int i, int wall, double nx, double ny, double nz, double overlap,
                                     double area_growth) {
  double* q = beads_.charge.data();
  double dq;
  if (area_growth > 0) {
    const double to_i = beads_.radius[i] - 0.5 * overlap;
    const double field_normal =
        others_field_normal(i, -1, nx, ny, nz, overlap) + kCoulombConstant * q[i] / (to_i * to_i);
    dq = law_.transfer(area_growth, wall_potential_, field_normal);
    collisions_.transferred[1 + wall] += dq;
  } else if (area_growth < 0) {
    dq = law_.relaxation(q[i], 0.0);
    collisions_.relaxed[1 + wall] += dq;
  } else {
    return;
  }
  q[i] += dq;
  // every bit a bead gains, the wall loses (compensated sum, so that Σq + walls stays 0 to rounding)
  const double add = -dq - wall_charge_error_[wall];
  const double total = wall_charge_[wall] + add;
  wall_charge_error_[wall] = (total - wall_charge_[wall]) - add;
  wall_charge_[wall] = total;
}

void DemSystem::set_reference_field(bool on) {
  reference_field_ = on;
  field_.set_reference(on);
}

void DemSystem::reset_charges(double initial_charge) {
  for (double& q : beads_.charge) q = initial_charge;
  for (int w = 0; w < kWallCount; ++w) wall_charge_[w] = wall_charge_error_[w] = 0;
  collisions_ = CollisionCounters();
  field_.reset();
  forces_current_ = false;
}

void DemSystem::coulomb_forces() {
  const std::size_t n = beads_.size();
  double* __restrict fx = beads_.fx.data();
  double* __restrict fy = beads_.fy.data();
  double* __restrict fz = beads_.fz.data();
  const double* __restrict q = beads_.charge.data();
  const double* __restrict ex = field_.ex.data();
  const double* __restrict ey = field_.ey.data();
  const double* __restrict ez = field_.ez.data();
  for (std::size_t i = 0; i < n; ++i) {
    fx[i] += q[i] * ex[i];
    fy[i] += q[i] * ey[i];
    fz[i] += q[i] * ez[i];
  }
  if (!applied_.active()) return;
  const Beads& b = beads_;
  for (std::size_t i = 0; i < n; ++i) {
    double ax = 0, ay = 0, az = 0;
    add_applied_field(b.x[i], b.y[i], b.z[i], ax, ay, az);
    fx[i] += q[i] * ax;
    fy[i] += q[i] * ay;
    fz[i] += q[i] * az;
  }
}

double DemSystem::bead_charge() const {
  double sum = 0;
  for (double c : beads_.charge) sum += c;
  return sum;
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
