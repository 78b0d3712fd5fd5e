#include "core/dem.h"

#include <algorithm>
#include <cmath>
#include <new>
#include <stdexcept>
#include <string>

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
  // (φ_box − φ_bead)/e, V: positive charges the bead positive
  exchange_.configure({c.charging.tunnelling_distance, c.charging.relaxation_fraction, c.time_step},
                      c.box_material.work_function - c.bead_material.work_function);
  field_.configure(c.charging.field);
  field_.set_time_step(c.time_step);
  field_.configure_applied(c.charging.plate_field, c.charging.external_field, c.box_radius);
  box_.radius = c.box_radius;
  box_.lid_enabled = c.lid_enabled;
  box_.lid_height = c.lid_height;
  box_.side_contact_radius = c.side_wall_contact_radius;
  neighbours_.configure(c.bead_radius(), skin_, box_.radius);
  plate_ = shaker_.at(time_);
  block_steps_ = c.stepper == RigConfig::Stepper::block ? c.block_steps : 0;
  block_dense_share_ = c.block_dense_share;
  block_masked_share_ = c.block_masked_share;
}

void DemSystem::add_bead(double x, double y, double z, double radius) {
  end_flights();
  beads_.add(x, y, z, radius, bead_density_);
  max_radius_ = std::max(max_radius_, radius);
  forces_current_ = false;
  lists_current_ = false;
}

void DemSystem::reset_contacts() {
  end_flights();
  wall_slots_ = WallSlots();
  wall_slots_.resize(beads_.size());
  neighbours_ = NeighbourList();
  neighbours_.configure(max_radius_, skin_, box_.radius);
  neighbours_.rebuild(beads_);
  lists_current_ = true;
  forces_current_ = false;
}

void DemSystem::apply_drive(const ShakerDrive& drive) {
  end_flights();  // a flight's bounds took the plate's motion of the drive before
  shaker_.forget_before(time_);  // drives superseded before now: a rig commanded often keeps a short list
  shaker_.apply(drive);
  plate_ = shaker_.at(time_);
}

void DemSystem::set_shaker(const ShakerMotion& motion) {
  end_flights();
  shaker_ = motion;
  plate_ = shaker_.at(time_);
}

void DemSystem::set_time(double t) {
  end_flights();
  time_ = t;
  plate_ = shaker_.at(time_);
  forces_current_ = false;
}

namespace {

// v += (h/2) F/m and ω += (h/2) T/I, then (drift) x += h v. Flat arrays, no aliasing: vectorised.
// kKicks 2: the last step's second half kick and this step's first, both with the forces F(t), one after the
// other in one pass: each addition as one kick makes it, so the same bits as two kicks, at half the loads
// and stores.
template <int kKicks>
void kick(std::size_t n, double half, double* __restrict vx, double* __restrict vy, double* __restrict vz,
          double* __restrict wx, double* __restrict wy, double* __restrict wz, const double* __restrict fx,
          const double* __restrict fy, const double* __restrict fz, const double* __restrict tx,
          const double* __restrict ty, const double* __restrict tz, const double* __restrict inv_mass,
          const double* __restrict inv_inertia) {
  for (std::size_t i = 0; i < n; ++i) {
    const double a = half * inv_mass[i], b = half * inv_inertia[i];
    for (int k = 0; k < kKicks; ++k) {
      vx[i] += a * fx[i];
      vy[i] += a * fy[i];
      vz[i] += a * fz[i];
      wx[i] += b * tx[i];
      wy[i] += b * ty[i];
      wz[i] += b * tz[i];
    }
  }
}

// The share of the bed's beads that must be the side wall's candidates for wall_contacts to take the side
// wall in lanes: the lanes cost every bead about a quarter of what a contact costs one by one (perf, the
// charged 1 g bed; below that share, the uncharged bed's few contacts cost more in lanes than one by one)
constexpr double kSideLanesShare = 0.25;

// The side wall's contact with every bead of the bed side by side (DemSystem::side_wall_in_lanes): `count`
// beads, a multiple of the vector width, each through the same operations as wall_contacts' passes take a
// side-wall contact (its geometry, wall_contact, hertz_mindlin, record_contact's area, the force and torque,
// the charge exchange's dq), each choice a select, so that the loop runs in lanes. Out: per bead whether it
// touches, whether its episode began, its approach speed (m/s), overlap (m), area growth (m²) and dq (C);
// its spring and area (side wall's) and its force and torque updated in place where it touches.
// kFlat: the side wall is flat (wall_radius 0, the default), so the law's radius is the bead's and its
// division is left out: the lanes wait on the divider (nine divisions and five square roots a bead).
// (Not inlined, and its constants as locals: GCC 12 vectorises it so.)
template <bool kCharging, bool kFlat>
__attribute__((noinline)) void side_wall_lanes(
    int count, double box_radius, double wall_radius, double wall_velocity, double youngs, double shear,
    double alpha, double friction, double dt, double tunnelling, double relaxation_fraction, double law_step,
    double potential, const double* __restrict x, const double* __restrict y, const double* __restrict vx,
    const double* __restrict vy, const double* __restrict vz, const double* __restrict wx,
    const double* __restrict wy, const double* __restrict wz, const double* __restrict rad,
    const double* __restrict mass, const double* __restrict q, const double* __restrict ex,
    const double* __restrict ey, const double* __restrict ez, double* __restrict area, double* __restrict sx,
    double* __restrict sy, double* __restrict sz, double* __restrict fx, double* __restrict fy,
    double* __restrict fz, double* __restrict tx, double* __restrict ty, double* __restrict tz,
    double* __restrict touching, double* __restrict fresh, double* __restrict speed, double* __restrict depth,
    double* __restrict growth, double* __restrict dq) {
  for (int k = 0; k < count; ++k) {
    const ContactConstants c{youngs, shear, alpha, friction};
    const ChargingLaw law{tunnelling, relaxation_fraction, law_step};
    // the geometry, as wall_contacts' pass 2 takes it
    const double ri = rad[k], nz = 0;
    const SideWallGeometry g = side_wall_geometry(x[k], y[k], ri, box_radius);
    const double overlap = g.overlap, nx = g.nx, ny = g.ny;
    // wall_contact's
    double rvx, rvy, rvz;
    wall_point_velocity(ri, vx[k], vy[k], vz[k], wx[k], wy[k], wz[k], nx, ny, nz, wall_velocity, rvx, rvy, rvz);
    const double radius_eff = kFlat ? ri : wall_law_radius(ri, wall_radius);  // (wall_law_radius's select)
    // the law
    double spring_x = sx[k], spring_y = sy[k], spring_z = sz[k];
    const ContactForce f =
        hertz_mindlin(overlap, nx, ny, nz, rvx, rvy, rvz, radius_eff, mass[k], c, dt, spring_x, spring_y, spring_z);
    // the episode: touching, ended (its spring and area forgotten), or neither
    const double area_before = area[k];
    const bool touches = g.touches();  // overlap > 0
    const bool ended = !touches & (area_before != 0);
    sx[k] = touches ? spring_x : (ended ? 0.0 : sx[k]);
    sy[k] = touches ? spring_y : (ended ? 0.0 : sy[k]);
    sz[k] = touches ? spring_z : (ended ? 0.0 : sz[k]);
    const double area_now = contact_area(2 * ri, overlap);  // a wall's R* = 2 R_i (set_wall_contact_extent)
    area[k] = touches ? area_now : (ended ? 0.0 : area_before);
    const double grown = touches ? area_now - area_before : 0.0;
    touching[k] = touches ? 1.0 : 0.0;
    fresh[k] = touches & (area_before == 0) ? 1.0 : 0.0;
    speed[k] = rvx * nx + rvy * ny + rvz * nz;
    depth[k] = overlap;
    growth[k] = grown;
    // the force and torque R_i n̂ × F_t
    fx[k] = touches ? fx[k] + f.fx : fx[k];
    fy[k] = touches ? fy[k] + f.fy : fy[k];
    fz[k] = touches ? fz[k] + f.fz : fz[k];
    tx[k] = touches ? tx[k] + ri * (ny * f.tangential_z - nz * f.tangential_y) : tx[k];
    ty[k] = touches ? ty[k] + ri * (nz * f.tangential_x - nx * f.tangential_z) : ty[k];
    tz[k] = touches ? tz[k] + ri * (nx * f.tangential_y - ny * f.tangential_x) : tz[k];
    if (kCharging) {
      // the exchange's dq (at_wall): E_c · n̂ (FieldSolver::production_wall_normal, no applied field),
      // transfer while the area grows (the same functions as the contact-by-contact path: near saturation the
      // transfer's difference cancels, and a product fused otherwise would move its last bits)
      const double field_normal = wall_field_normal(ex[k], ey[k], ez[k], nx, ny, nz, 0.0, q[k],
                                                    wall_contact_distance(ri, overlap));
      const double transfer = law.transfer(grown, potential, field_normal), relaxation = law.relaxation(q[k], 0.0);
      dq[k] = grown > 0 ? transfer : relaxation;
    }
  }
}

// F += q E. (Its pointers as a function's restrict parameters: with them as restrict locals of the member
// function, GCC took this loop one bead at a time, reloading q after every store; the disassembly.)
void add_charge_forces(std::size_t n, const double* __restrict q, const double* __restrict ex,
                       const double* __restrict ey, const double* __restrict ez, double* __restrict fx,
                       double* __restrict fy, double* __restrict fz) {
  for (std::size_t i = 0; i < n; ++i) {
    fx[i] += q[i] * ex[i];
    fy[i] += q[i] * ey[i];
    fz[i] += q[i] * ez[i];
  }
}

// x += h v, and in the same pass what the step guards read (step_guard.h): a sum that is finite only if
// every new position and the velocity it came from are, the lowest and highest z and the largest x² + y².
// Eight fixed lanes, so that the survey vectorises with the drift and costs next to nothing.
DriftSurvey drift(std::size_t n, double h, double* __restrict x, double* __restrict y, double* __restrict z,
                  const double* __restrict vx, const double* __restrict vy, const double* __restrict vz) {
  constexpr std::size_t kLanes = 8;
  double sum[kLanes] = {}, low[kLanes], high[kLanes], radial[kLanes] = {};
  for (std::size_t l = 0; l < kLanes; ++l) low[l] = HUGE_VAL, high[l] = -HUGE_VAL;
  auto one = [&](std::size_t i, std::size_t l) {
    x[i] += h * vx[i];
    y[i] += h * vy[i];
    z[i] += h * vz[i];
    sum[l] += (x[i] + y[i] + z[i]) + (vx[i] + vy[i] + vz[i]);
    low[l] = z[i] < low[l] ? z[i] : low[l];
    high[l] = z[i] > high[l] ? z[i] : high[l];
    const double r2 = x[i] * x[i] + y[i] * y[i];
    radial[l] = r2 > radial[l] ? r2 : radial[l];
  };
  const std::size_t blocked = n - n % kLanes;
  for (std::size_t i0 = 0; i0 < blocked; i0 += kLanes)
    for (std::size_t l = 0; l < kLanes; ++l) one(i0 + l, l);
  for (std::size_t i = blocked; i < n; ++i) one(i, i - blocked);
  DriftSurvey s{0, HUGE_VAL, -HUGE_VAL, 0};
  for (std::size_t l = 0; l < kLanes; ++l) {
    s.finite_sum += sum[l];
    s.z_min = std::min(s.z_min, low[l]);
    s.z_max = std::max(s.z_max, high[l]);
    s.r2_max = std::max(s.r2_max, radial[l]);
  }
  return s;
}

}  // namespace

void DemSystem::step() {
  if (block_steps_ > 0)
    step_block();
  else
    step_fixed();
}

void DemSystem::set_block_steps(int block_steps) {
  if (block_steps < 0 || (block_steps & (block_steps - 1)) != 0)
    throw std::invalid_argument("block steps: " + std::to_string(block_steps) + "; allowed: 0 or a power of two");
  end_flights();
  block_steps_ = block_steps;
}

void DemSystem::step_fixed() {
  const std::size_t n = beads_.size();
  if (!lists_current_) reset_contacts();
  if (!forces_current_) {
    settle_kick();  // (with the forces it was pending with)
    plate_ = shaker_.at(time_);  // the drive may have changed since the last step
    compute_forces();
  }
  Beads& b = beads_;
  const double half = 0.5 * dt_;
  (kick_pending_ ? kick<2> : kick<1>)(n, half, b.vx.data(), b.vy.data(), b.vz.data(), b.wx.data(), b.wy.data(),
                                      b.wz.data(), b.fx.data(), b.fy.data(), b.fz.data(), b.tx.data(), b.ty.data(),
                                      b.tz.data(), b.inv_mass.data(), b.inv_inertia.data());
  kick_pending_ = false;
  survey_ = drift(n, dt_, b.x.data(), b.y.data(), b.z.data(), b.vx.data(), b.vy.data(), b.vz.data());
  ++steps_;
  survey_step_ = steps_;
  time_ += dt_;
  plate_ = shaker_.at(time_);  // §3: the box moves with the plate
  neighbours_.update(beads_);
  compute_forces();
  kick_pending_ = true;  // the second half kick: with the next step's first, or at a look at the beads
}

void DemSystem::settle_kick() const {
  if (!kick_pending_) return;
  Beads& b = beads_;
  kick<1>(b.size(), 0.5 * dt_, b.vx.data(), b.vy.data(), b.vz.data(), b.wx.data(), b.wy.data(), b.wz.data(),
          b.fx.data(), b.fy.data(), b.fz.data(), b.tx.data(), b.ty.data(), b.tz.data(), b.inv_mass.data(),
          b.inv_inertia.data());
  kick_pending_ = false;
}

void DemSystem::compute_forces() {
  deepest_ = DeepestContact();
  gravity_forces();                                              // §1
  if (charging_) field_.update(beads_, steps_);  // §4: the field of the charges before this step's exchange
  pair_contacts();                               // §2, and §5–6 at each contact
  wall_contacts();
  if (charging_) coulomb_forces();               // §4
  forces_current_ = true;
}

void DemSystem::gravity_forces() {
  const std::size_t n = beads_.size();
  double* fz = beads_.fz.data();
  const double* m = beads_.mass.data();
  std::fill(beads_.fx.begin(), beads_.fx.end(), 0.0);
  std::fill(beads_.fy.begin(), beads_.fy.end(), 0.0);
  for (std::size_t i = 0; i < n; ++i) fz[i] = -m[i] * gravity_;
  std::fill(beads_.tx.begin(), beads_.tx.end(), 0.0);
  std::fill(beads_.ty.begin(), beads_.ty.end(), 0.0);
  std::fill(beads_.tz.begin(), beads_.tz.end(), 0.0);
}

void DemSystem::add_pair_force(int i, int j, const Contact& contact, const ContactForce& f) {
  Beads& b = beads_;
  b.fx[i] += f.fx; b.fy[i] += f.fy; b.fz[i] += f.fz;
  b.fx[j] -= f.fx; b.fy[j] -= f.fy; b.fz[j] -= f.fz;
  const double nx = contact.nx, ny = contact.ny, nz = contact.nz;
  const double cx = ny * f.tangential_z - nz * f.tangential_y, cy = nz * f.tangential_x - nx * f.tangential_z,
               cz = nx * f.tangential_y - ny * f.tangential_x;
  // the lever arm is the distance to the contact point, R − δ/2 (LAMMPS's pair granular; the sliding
  // velocity takes R ω)
  const double ri = b.radius[i] - 0.5 * contact.overlap, rj = b.radius[j] - 0.5 * contact.overlap;
  b.tx[i] += ri * cx; b.ty[i] += ri * cy; b.tz[i] += ri * cz;
  b.tx[j] += rj * cx; b.ty[j] += rj * cy; b.tz[j] += rj * cz;
}

void DemSystem::pair_contacts(const int* listed, int listed_count) {
  const double* __restrict x = beads_.x.data(); const double* __restrict y = beads_.y.data();
  const double* __restrict z = beads_.z.data(); const double* __restrict rad = beads_.radius.data();
  const int* __restrict owner = neighbours_.owner.data();
  const int* __restrict nbr = neighbours_.neighbour.data();
  PairSlots& s = neighbours_.slots;
  double* __restrict area = s.contact_area.data();
  const int pairs = static_cast<int>(neighbours_.pair_count());

  // pass 1: the slots that touch now or touched at the last step
  if (candidates_.size() < static_cast<std::size_t>(pairs)) candidates_.resize(pairs + pairs / 2);
  int* __restrict cand = candidates_.data();
  const int count = listed ? touching_slots<true>(listed, listed_count, owner, nbr, x, y, z, rad, area, cand)
                           : touching_slots<false>(nullptr, pairs, owner, nbr, x, y, z, rad, area, cand);

  // pass 2: each contact's law, exchange and count
  double* xi_x = s.xi_x.data(); double* xi_y = s.xi_y.data(); double* xi_z = s.xi_z.data();
  const PlateCharge plate = exchange_.plate(plate_.displacement);
  for (int c = 0; c < count; ++c) {
    const int k = cand[c], i = owner[k], j = nbr[k];
    const double dx = x[j] - x[i], dy = y[j] - y[i], dz = z[j] - z[i];
    const double contact_distance = rad[i] + rad[j];
    const double dist2 = dx * dx + dy * dy + dz * dz;
    if (dist2 >= contact_distance * contact_distance) {  // the episode ended: forget the spring
      xi_x[k] = xi_y[k] = xi_z[k] = 0;
      area[k] = 0;
      continue;
    }
    const Contact contact = bead_contact(beads_, i, j, dx, dy, dz, std::sqrt(dist2));
    const double fraction = contact.overlap / (2 * std::min(rad[i], rad[j]));
    if (fraction > deepest_.overlap_fraction) deepest_ = {fraction, i, j, -1};
    const ContactForce f = hertz_mindlin(contact, bead_bead_, dt_, xi_x[k], xi_y[k], xi_z[k]);
    const double area_growth = exchange_.record_contact(contact, area[k], kBeadBead);
    if (charging_) exchange_.at_pair(beads_, field_, plate, contact, i, j, area_growth);
    add_pair_force(i, j, contact, f);
  }
}

void DemSystem::wall_contacts(const int* which, int count) {
  const int n = which ? count : static_cast<int>(beads_.size());
  const Beads& b = beads_;
  const double* __restrict x = b.x.data(); const double* __restrict y = b.y.data();
  const double* __restrict z = b.z.data(); const double* __restrict rad = b.radius.data();
  const double zp = plate_.displacement, vp = plate_.velocity;
  const double lid_z = zp + box_.lid_height, box_radius = box_.radius;
  const bool lid_enabled = box_.lid_enabled;
  // The whole bed (the fixed path, a dense plan) may meet the side wall in lanes, every bead side by side
  // (side_wall_in_lanes), once a quarter of its beads or more are the side wall's candidates: a charged
  // bed keeps most of its beads pressed on it at every step. (The same contacts give the same bits either
  // way. The reference field and the applied fields take them one by one.)
  const bool lanes_allowed =
      side_lanes_allowed_ && !which && (!charging_ || (!field_.reference() && !field_.applied_active()));
  if (wall_batch_.capacity() < kWallCount * beads_.size()) {  // once: the step then allocates nothing
    wall_batch_.reserve(kWallCount * beads_.size());
    wall_candidates_.resize(kWallCount * beads_.size());
    wall_batch_beads_.resize(kWallCount * beads_.size());
    wall_area_growth_.resize(kWallCount * beads_.size());
    wall_flags_.resize(kWallCount * beads_.size());
  }
  double* area[kWallCount], *spring_x[kWallCount], *spring_y[kWallCount], *spring_z[kWallCount];
  for (int w = 0; w < kWallCount; ++w) {
    area[w] = wall_slots_.contact_area[w].data();
    spring_x[w] = wall_slots_.xi_x[w].data();
    spring_y[w] = wall_slots_.xi_y[w].data();
    spring_z[w] = wall_slots_.xi_z[w].data();
  }

  // The passes have no branch on which walls a bead touches, which the bed decides contact by contact (the
  // old loop's time sat after those branches and the side wall's square root and division, perf).
  // pass 1: for each wall, the beads (in order) that touch it now or touched it at the last step
  int* __restrict on_plate = wall_candidates_.data();
  int* __restrict on_side = on_plate + beads_.size();
  int* __restrict on_lid = on_side + beads_.size();
  int plate_count = 0, side_count = 0, lid_count = 0;
  const double* __restrict plate_area = area[kPlate];
  const double* __restrict side_area = area[kSideWall];
  const double* __restrict lid_area = area[kLid];
  const auto candidate = [&](int i, int& plate, int& side, int& lid) {  // 1: a candidate of that wall
    const double ri = rad[i], reach = box_radius - ri;
    plate = (ri - (z[i] - zp) > 0) | (plate_area[i] != 0);
    side = (x[i] * x[i] + y[i] * y[i] > reach * reach) | (side_area[i] != 0);
    lid = (lid_enabled & (z[i] + ri - lid_z > 0)) | (lid_area[i] != 0);
  };
  const auto list = [&](int i, int plate, int side, int lid) {  // i onto each wall's list it is a candidate of
    on_plate[plate_count] = i;
    plate_count += plate;
    on_side[side_count] = i;
    side_count += side;
    on_lid[lid_count] = i;
    lid_count += lid;
  };
  bool side_in_lanes = false;
  if (!which) {  // the whole bed (the fixed path, a dense plan): the tests over whole arrays first, in lanes
    int* __restrict plate_flag = wall_flags_.data();
    int* __restrict side_flag = plate_flag + n;
    int* __restrict lid_flag = side_flag + n;
    for (int i = 0; i < n; ++i) candidate(i, plate_flag[i], side_flag[i], lid_flag[i]);
    int plate_total = 0, side_total = 0, lid_total = 0;
    for (int i = 0; i < n; ++i) {
      plate_total += plate_flag[i];
      side_total += side_flag[i];
      lid_total += lid_flag[i];
    }
    side_in_lanes = lanes_allowed && side_total >= kSideLanesShare * double(n);
    // then a list only for each wall that has candidates and takes them one by one (a charged bed's side
    // wall goes in lanes; a bed without a lid has none), one count per loop
    const auto list_all = [n](const int* __restrict flag, int* __restrict on) {
      int count = 0;
      for (int i = 0; i < n; ++i) {
        on[count] = i;
        count += flag[i];
      }
      return count;
    };
    if (plate_total > 0) plate_count = list_all(plate_flag, on_plate);
    if (side_total > 0 && !side_in_lanes) side_count = list_all(side_flag, on_side);
    if (lid_total > 0) lid_count = list_all(lid_flag, on_lid);
  } else {
    for (int c = 0; c < n; ++c) {
      int plate, side, lid;
      candidate(which[c], plate, side, lid);
      list(which[c], plate, side, lid);
    }
  }
  if (side_in_lanes) ++side_lane_steps_;  // (its beads not into the batch)
  if (plate_count + side_count + lid_count == 0 && !side_in_lanes) return;  // (most steps of a block stepper's few active beads)

  // pass 2: each wall as a plane locally (overlap, normal toward the wall), its touching beads into the
  // batch wall after wall, from first[wall] on (each bead's walls still in turn: plate, side wall, lid); an
  // episode that ended forgets its spring
  int touching = 0, first[kWallCount + 1];
  int* __restrict batch_bead = wall_batch_beads_.data();
  const auto touch = [&](int wall, const int* bead, int count, auto geometry) {
    first[wall] = touching;
    double* __restrict wall_area = area[wall];
    double* __restrict sx = spring_x[wall]; double* __restrict sy = spring_y[wall];
    double* __restrict sz = spring_z[wall];
    // the walls move with the plate along z; only the side wall may be curved (a cross-check probe)
    const double wall_radius = wall == kSideWall ? box_.side_contact_radius : 0.0;
    for (int c = 0; c < count; ++c) {
      const int i = bead[c];
      double overlap, nx, ny, nz;
      geometry(i, overlap, nx, ny, nz);
      const Contact contact = wall_contact(b, i, overlap, nx, ny, nz, vp, wall_radius);
      const bool touches = overlap > 0;
      wall_batch_.set(touching, contact, sx[i], sy[i], sz[i]);
      batch_bead[touching] = i;
      touching += touches;
      const bool ended = !touches & (wall_area[i] != 0);
      wall_area[i] = ended ? 0.0 : wall_area[i];
      sx[i] = ended ? 0.0 : sx[i];
      sy[i] = ended ? 0.0 : sy[i];
      sz[i] = ended ? 0.0 : sz[i];
    }
  };
  touch(kPlate, on_plate, plate_count, [&](int i, double& overlap, double& nx, double& ny, double& nz) {
    overlap = rad[i] - (z[i] - zp);
    nx = 0; ny = 0; nz = -1;
  });
  touch(kSideWall, on_side, side_count, [&](int i, double& overlap, double& nx, double& ny, double& nz) {
    const SideWallGeometry g = side_wall_geometry(x[i], y[i], rad[i], box_radius);
    overlap = g.overlap;
    nx = g.nx; ny = g.ny; nz = 0;
  });
  touch(kLid, on_lid, lid_count, [&](int i, double& overlap, double& nx, double& ny, double& nz) {
    overlap = lid_enabled ? z[i] + rad[i] - lid_z : -1;
    nx = 0; ny = 0; nz = 1;
  });
  first[kWallCount] = touching;
  if (touching == 0) {
    if (side_in_lanes) side_wall_in_lanes();
    return;
  }
  ContactBatch& batch = wall_batch_;
  batch.size = touching;

  // pass 3: the contact law of all of them at once
  batch.solve(bead_wall_, dt_);

  // pass 4: wall after wall, in that order, the spring back, the count and the area's growth, the force
  // and torque on the bead; then the wall's exchange
  double* __restrict growth = wall_area_growth_.data();
  double* __restrict fx = beads_.fx.data(); double* __restrict fy = beads_.fy.data();
  double* __restrict fz = beads_.fz.data(); double* __restrict tx = beads_.tx.data();
  double* __restrict ty = beads_.ty.data(); double* __restrict tz = beads_.tz.data();
  const double* __restrict wnx = batch.nx.data(); const double* __restrict wny = batch.ny.data();
  const double* __restrict wnz = batch.nz.data();
  const double* __restrict wfx = batch.fx.data(); const double* __restrict wfy = batch.fy.data();
  const double* __restrict wfz = batch.fz.data();
  const double* __restrict ftx = batch.tangential_x.data(); const double* __restrict fty = batch.tangential_y.data();
  const double* __restrict ftz = batch.tangential_z.data();
  for (int w = 0; w < kWallCount; ++w) {
    if (w == kSideWall && side_in_lanes) {  // (its beads are not in the batch)
      side_wall_in_lanes();
      continue;
    }
    double* __restrict wall_area = area[w];
    double* __restrict sx = spring_x[w]; double* __restrict sy = spring_y[w]; double* __restrict sz = spring_z[w];
    for (int k = first[w]; k < first[w + 1]; ++k) {
      const int i = batch_bead[k];
      const double ri = rad[i];
      sx[i] = batch.xi_x[k];
      sy[i] = batch.xi_y[k];
      sz[i] = batch.xi_z[k];
      const double overlap = batch.overlap[k];
      note_wall_depth(i, ri, overlap, w);
      growth[k] = exchange_.record_contact(batch.wall_contact(k, ri), wall_area[i], wall_contact_type(w));
      fx[i] += wfx[k]; fy[i] += wfy[k]; fz[i] += wfz[k];
      tx[i] += ri * (wny[k] * ftz[k] - wnz[k] * fty[k]);
      ty[i] += ri * (wnz[k] * ftx[k] - wnx[k] * ftz[k]);
      tz[i] += ri * (wnx[k] * fty[k] - wny[k] * ftx[k]);
    }
    if (charging_)
      exchange_.at_wall(beads_, field_, zp, w, first[w], first[w + 1], batch_bead, growth,
                        [&](int k) { return batch.wall_contact(k, rad[batch_bead[k]]); });
  }
}

void DemSystem::side_wall_in_lanes() {
  // every bead through side_wall_lanes: the whole vector widths on the beads' own arrays, the rest (fewer
  // than kLanes beads) copied into one padded tile and back, so that every bead takes the loop's vector
  // body (its scalar remainder fuses some products into FMAs differently, as ContactBatch::solve found)
  constexpr int kLanes = ContactBatch::kLanes;
  const int n = static_cast<int>(beads_.size());
  Beads& b = beads_;
  SideWallLanes& s = side_lanes_;
  if (s.touching.size() < static_cast<std::size_t>(n))
    for (auto* v : {&s.touching, &s.fresh, &s.speed, &s.depth, &s.growth, &s.dq}) v->resize(n);
  const double* ex = charging_ ? field_.ex.data() : nullptr;
  const double* ey = charging_ ? field_.ey.data() : nullptr;
  const double* ez = charging_ ? field_.ez.data() : nullptr;
  const ChargingLaw& law = exchange_.law();
  const ContactConstants& c = bead_wall_;
  const auto run = [&](int count, const double* x, const double* y, const double* vx, const double* vy,
                       const double* vz, const double* wx, const double* wy, const double* wz, const double* rad,
                       const double* mass, const double* q, const double* fex, const double* fey, const double* fez,
                       double* area, double* sx, double* sy, double* sz, double* fx, double* fy, double* fz,
                       double* tx, double* ty, double* tz, double* touching, double* fresh, double* speed,
                       double* depth, double* growth, double* dq) {
    const bool flat = box_.side_contact_radius == 0;
    const auto lanes = charging_ ? (flat ? side_wall_lanes<true, true> : side_wall_lanes<true, false>)
                                 : (flat ? side_wall_lanes<false, true> : side_wall_lanes<false, false>);
    lanes(count, box_.radius, box_.side_contact_radius, plate_.velocity, c.youngs_eff, c.shear_eff, c.damping_alpha,
          c.friction, dt_, law.tunnelling_distance, law.relaxation_fraction, law.time_step,
          exchange_.wall_potential(), x, y, vx, vy, vz, wx, wy, wz, rad, mass, q, fex, fey, fez, area, sx, sy, sz,
          fx, fy, fz, tx, ty, tz, touching, fresh, speed, depth, growth, dq);
  };
  double* area = wall_slots_.contact_area[kSideWall].data();
  double* sx = wall_slots_.xi_x[kSideWall].data();
  double* sy = wall_slots_.xi_y[kSideWall].data();
  double* sz = wall_slots_.xi_z[kSideWall].data();
  const int whole = n - n % kLanes;
  if (whole > 0)
    run(whole, b.x.data(), b.y.data(), b.vx.data(), b.vy.data(), b.vz.data(), b.wx.data(), b.wy.data(), b.wz.data(),
        b.radius.data(), b.mass.data(), b.charge.data(), ex, ey, ez, area, sx, sy, sz, b.fx.data(), b.fy.data(),
        b.fz.data(), b.tx.data(), b.ty.data(), b.tz.data(), s.touching.data(), s.fresh.data(), s.speed.data(),
        s.depth.data(), s.growth.data(), s.dq.data());
  if (whole < n) {
    // the tile: its empty lanes all zeros, a point at the axis, far from the wall (they touch nothing)
    constexpr int kIn = 14, kInOut = 10, kOut = 6;
    double in[kIn][kLanes] = {}, io[kInOut][kLanes] = {}, out[kOut][kLanes] = {};
    const double* from[kIn] = {b.x.data(), b.y.data(), b.vx.data(), b.vy.data(), b.vz.data(), b.wx.data(),
                               b.wy.data(), b.wz.data(), b.radius.data(), b.mass.data(), b.charge.data(),
                               ex, ey, ez};  // (the field's null without charging: its lanes stay zero)
    double* both[kInOut] = {area, sx, sy, sz, b.fx.data(), b.fy.data(), b.fz.data(), b.tx.data(), b.ty.data(),
                            b.tz.data()};
    double* to[kOut] = {s.touching.data(), s.fresh.data(), s.speed.data(), s.depth.data(), s.growth.data(),
                        s.dq.data()};
    const int rest = n - whole;
    for (int a = 0; a < kIn; ++a)
      if (from[a])
        for (int l = 0; l < rest; ++l) in[a][l] = from[a][whole + l];
    for (int a = 0; a < kInOut; ++a)
      for (int l = 0; l < rest; ++l) io[a][l] = both[a][whole + l];
    run(kLanes, in[0], in[1], in[2], in[3], in[4], in[5], in[6], in[7], in[8], in[9], in[10], in[11], in[12],
        in[13], io[0], io[1], io[2], io[3], io[4], io[5], io[6], io[7], io[8], io[9], out[0], out[1], out[2],
        out[3], out[4], out[5]);
    for (int a = 0; a < kInOut; ++a)
      for (int l = 0; l < rest; ++l) both[a][whole + l] = io[a][l];
    for (int a = 0; a < kOut; ++a)
      for (int l = 0; l < rest; ++l) to[a][whole + l] = out[a][l];
  }
  // in bead order, as the contact-by-contact passes take them: the deepest contact (a report), the counts,
  // the exchange
  // (a charged bed's side-wall contacts are seldom the step's deepest: first, in lanes, whether any passes
  // note_wall_depth's first test against the deepest so far; one that fails it fails it against any deeper)
  const double deepest_before = deepest_.overlap_fraction;
  int deeper = 0;
  for (int i = 0; i < n; ++i) deeper += (s.touching[i] != 0) & (s.depth[i] > deepest_before * (2 * b.radius[i]));
  if (deeper > 0)
    for (int i = 0; i < n; ++i)
      if (s.touching[i] != 0) note_wall_depth(i, b.radius[i], s.depth[i], kSideWall);
  exchange_.settle_wall_lanes(b.charge.data(), kSideWall, n, s.touching.data(), s.fresh.data(), s.speed.data(),
                              s.growth.data(), s.dq.data(), charging_);
}

void DemSystem::set_reference_field(bool on) {
  end_flights();
  field_.set_reference(on);
}

void DemSystem::reset_charges(double initial_charge) {
  end_flights();
  for (double& q : beads_.charge) q = initial_charge;
  exchange_.reset();
  field_.reset();
  forces_current_ = false;
}

void DemSystem::coulomb_forces() {
  const std::size_t n = beads_.size();
  double* fx = beads_.fx.data();
  double* fy = beads_.fy.data();
  double* fz = beads_.fz.data();
  const double* q = beads_.charge.data();
  add_charge_forces(n, q, field_.ex.data(), field_.ey.data(), field_.ez.data(), fx, fy, fz);
  if (!field_.applied_active()) return;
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
  double sum = 0;  // (charges change only at contacts, of active beads: never stale)
  for (double c : beads_.charge) sum += c;
  return sum;
}

double DemSystem::kinetic_energy() const {
  sync_view();
  double e = 0;
  for (std::size_t i = 0; i < beads_.size(); ++i) {
    const double v2 = beads_.vx[i] * beads_.vx[i] + beads_.vy[i] * beads_.vy[i] + beads_.vz[i] * beads_.vz[i];
    const double w2 = beads_.wx[i] * beads_.wx[i] + beads_.wy[i] * beads_.wy[i] + beads_.wz[i] * beads_.wz[i];
    e += 0.5 * beads_.mass[i] * v2 + 0.5 * w2 / beads_.inv_inertia[i];
  }
  return e;
}

double DemSystem::potential_energy() const {
  sync_view();
  double e = 0;
  for (std::size_t i = 0; i < beads_.size(); ++i) e += beads_.mass[i] * gravity_ * beads_.z[i];
  return e;
}

double DemSystem::rms_speed() const {
  sync_view();
  if (beads_.size() == 0) return 0;
  double s = 0;
  for (std::size_t i = 0; i < beads_.size(); ++i)
    s += beads_.vx[i] * beads_.vx[i] + beads_.vy[i] * beads_.vy[i] + beads_.vz[i] * beads_.vz[i];
  return std::sqrt(s / beads_.size());
}

}  // namespace tribo
