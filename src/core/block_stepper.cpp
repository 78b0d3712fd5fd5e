// The block stepper (integration.stepper: block; docs/physics.md, "Block time steps"). The vibrated bed
// is a granular gas: a bead spends most of its time in free flight, where velocity Verlet under a constant
// acceleration is the parabola x0 + v0 τ + a τ²/2. So the time steps are grouped into flight intervals of
// at most integration.block_steps steps, aligned on multiples of it. At an interval's start every bead is
// at the current step; each bead that touches something, or could before the interval ends, is active:
// it steps at every time step through the fixed path's kernels (velocity Verlet, Hertz–Mindlin with its
// spring history, the charge exchange). Every other bead flies: its position and velocity are the
// closed form from the interval's start, computed from the integer step count, never accumulated, under
// gravity and the field at the interval's start moving on by the field's linear extrapolation in time
// (the one the fixed path reads at every step): a = a0 + j τ, x = x0 + v0 τ + a0 τ²/2 + j τ³/6. A charge
// moved at an active bead's contact changes that field at step n_k by δ_k at each flying bead, which its
// flight takes from then on: x gains (q/m) Σ δ_k (n − n_k)² dt²/2. A re-basing, and with it a moved charge
// riding its bead's line, also changes the field's slope by ρ_k from n_k on: x gains (q/m) Σ ρ_k (n − n_k)³
// dt²/6. Both are kept as a cubic in n, four coefficients per component that the field solver adds to with
// the change (no pass over the flights, no restart). So every bead steps with
// the field the fixed path would give it. At the interval's end every bead is brought to that step and the
// forces of all of them are computed as the fixed path would. The interval also ends once the active beads
// have left the field's extrapolation by its motion tolerance, where the fixed path would sum the field anew
// (docs/model.md §4's bound), unless a few of them can be re-based in the field there (field_rebase_beads).
//
// "Could touch" is decided from bounds over the interval of τ seconds: a bead moves at most
// reach = margin × (|v| τ + |a| τ²/2) + 2 µm from where it starts; the plate, side wall and lid move with the
// plate, at most |ż_p| τ + (A ω² + 2 |dA/dt| ω) τ²/2; a pair of beads could touch if its gap is below the sum of
// their reaches, a bead and a wall if the gap is below its reach plus the wall's motion. An active bead's
// velocity may jump at a collision: once an active bead has moved beyond its reach less a step's worth,
// the interval ends at that step and a new plan is made, so no flying bead is ever reached unseen.
#include <algorithm>
#include <cmath>

#include "core/dem.h"

namespace tribo {

namespace {

constexpr double kReachFactor = 1.25;   // safety factor on the kinematic bound of a bead's motion
constexpr double kReachSlack = 2e-6;    // m, added to every reach: room for the step that crosses it
constexpr double kStepSlack = 1e-6;     // m, a step's worth of motion below the reach: the plan ends there

double norm(double x, double y, double z) { return std::sqrt(x * x + y * y + z * z); }

// The plate's motion over the drive in force at `now`, from its state `p`: the larger of the present and
// the target amplitude and frequency, and the ramp's rate of amplitude change.
struct PlateBounds {
  double omega = 0;      // rad/s
  double amplitude = 0;  // m
  double ramp_rate = 0;  // m/s, |dA/dt|
  double speed() const { return amplitude * omega; }  // m/s, the largest |ż_p| of the sine
};

PlateBounds plate_bounds(const ShakerMotion& motion, const PlateState& p, double now) {
  const ShakerDrive& d = motion.drive_at(now);
  PlateBounds b;
  b.omega = 2 * M_PI * std::max(p.frequency, d.frequency);
  b.amplitude = std::max(p.amplitude, d.amplitude);
  b.ramp_rate = d.ramp_duration > 0 ? std::fabs(d.amplitude - p.amplitude) / d.ramp_duration : 0.0;
  return b;
}

// the most the plate (and the box with it) moves in τ from its state `p`
double plate_travel(const PlateBounds& b, const PlateState& p, double tau) {
  const double acceleration = b.amplitude * b.omega * b.omega + 2 * b.ramp_rate * b.omega;
  return std::fabs(p.velocity) * tau + 0.5 * acceleration * tau * tau;
}

void merge(DriftSurvey& into, const DriftSurvey& s) {
  into.finite_sum += s.finite_sum;
  into.z_min = std::min(into.z_min, s.z_min);
  into.z_max = std::max(into.z_max, s.z_max);
  into.r2_max = std::max(into.r2_max, s.r2_max);
}

// One axis of sync_view: the flying beads' closed form at τ = `steps` × dt, branch-free over all beads (the
// active ones keep theirs), so that it vectorises
void flight_axis(std::size_t n, const double* __restrict flying_mask, const double* __restrict x0,
                 const double* __restrict v0, const double* __restrict a0, const double* __restrict jerk, double steps,
                 double dt, double* __restrict position, double* __restrict velocity) {
  const double tau = steps * dt, half_tau2 = 0.5 * tau * tau, sixth_tau3 = tau * tau * tau / 6;
  for (std::size_t i = 0; i < n; ++i) {
    const bool flying = flying_mask[i] != 0;
    const double x = x0[i] + v0[i] * tau + a0[i] * half_tau2 + jerk[i] * sixth_tau3;
    const double v = v0[i] + a0[i] * tau + jerk[i] * half_tau2;
    position[i] = flying ? x : position[i];
    velocity[i] = flying ? v : velocity[i];
  }
}

// The field's changes since the flights began (FlightPlan's moments): P(n) = c0 + c1 n + c2 n² + c3 n³
// (V/m·step², n the steps into the flights) adds k dt² P(n) to the position (k = q/m, dt2 = dt²), k dt P'(n)
// to the velocity and P''(n) to the field (n2 = n², n3 = n³)
inline double moved_position(double k, double c0, double c1, double c2, double c3, double n, double n2, double n3,
                             double dt2) {
  return k * dt2 * (((n2 * c2 + n * c1) + c0) + n3 * c3);
}
inline double moved_velocity(double k, double c1, double c2, double c3, double n, double n2, double dt) {
  return k * dt * ((2 * n * c2 + c1) + 3 * n2 * c3);
}
inline double moved_field(double c2, double c3, double n) { return 2 * c2 + 6 * n * c3; }

// the four coefficient arrays of one component
struct Coefficients {
  const double *c0, *c1, *c2, *c3;
  explicit Coefficients(const std::vector<double>* v) : c0(v[0].data()), c1(v[1].data()), c2(v[2].data()), c3(v[3].data()) {}
  double field(std::size_t i, double n) const { return moved_field(c2[i], c3[i], n); }
};

// One axis of sync_view with the field's changes' moments (charging on)
void flight_axis(std::size_t n, const double* __restrict flying_mask, const double* __restrict x0,
                 const double* __restrict v0, const double* __restrict a0, const double* __restrict jerk,
                 const double* __restrict q_over_m, const Coefficients& moments, double steps, double dt,
                 double* __restrict position, double* __restrict velocity) {
  const double tau = steps * dt, half_tau2 = 0.5 * tau * tau, sixth_tau3 = tau * tau * tau / 6;
  const double steps2 = steps * steps, steps3 = steps2 * steps, dt2 = dt * dt;
  const double* __restrict c0 = moments.c0; const double* __restrict c1 = moments.c1;
  const double* __restrict c2 = moments.c2; const double* __restrict c3 = moments.c3;
  for (std::size_t i = 0; i < n; ++i) {
    const bool flying = flying_mask[i] != 0;
    const double k = q_over_m[i];
    const double x = x0[i] + v0[i] * tau + a0[i] * half_tau2 + jerk[i] * sixth_tau3 +
                     moved_position(k, c0[i], c1[i], c2[i], c3[i], steps, steps2, steps3, dt2);
    const double v = v0[i] + a0[i] * tau + jerk[i] * half_tau2 + moved_velocity(k, c1[i], c2[i], c3[i], steps, steps2, dt);
    position[i] = flying ? x : position[i];
    velocity[i] = flying ? v : velocity[i];
  }
}

// The step's half kick over every bead, the flying ones masked (a plan with at least block_masked_share of
// its beads active): branch-free over whole arrays, so that it vectorises, where the active list's loop
// gathers bead by bead. An active bead takes the same operations as in that loop, so the run is the same.
// (Not inlined: inlined, GCC 12 does not vectorise it.)
__attribute__((noinline)) void masked_kick(
    std::size_t n, const double* __restrict flying_mask, double half, const double* __restrict inv_mass,
    const double* __restrict inv_inertia, const double* __restrict fx, const double* __restrict fy,
    const double* __restrict fz, const double* __restrict tx, const double* __restrict ty,
    const double* __restrict tz, double* __restrict vx, double* __restrict vy, double* __restrict vz,
    double* __restrict wx, double* __restrict wy, double* __restrict wz) {
  for (std::size_t i = 0; i < n; ++i) {
    const bool active = flying_mask[i] == 0;
    const double a = half * inv_mass[i], w = half * inv_inertia[i];
    const double kx = vx[i] + a * fx[i], ky = vy[i] + a * fy[i], kz = vz[i] + a * fz[i];
    const double sx = wx[i] + w * tx[i], sy = wy[i] + w * ty[i], sz = wz[i] + w * tz[i];
    vx[i] = active ? kx : vx[i];
    vy[i] = active ? ky : vy[i];
    vz[i] = active ? kz : vz[i];
    wx[i] = active ? sx : wx[i];
    wy[i] = active ? sy : wy[i];
    wz[i] = active ? sz : wz[i];
  }
}

// The active beads' forces set to gravity alone, torques to 0, the flying ones masked (as masked_kick)
__attribute__((noinline)) void masked_gravity(
    std::size_t n, const double* __restrict flying_mask, double gravity, const double* __restrict mass,
    double* __restrict fx, double* __restrict fy, double* __restrict fz, double* __restrict tx,
    double* __restrict ty, double* __restrict tz) {
  for (std::size_t i = 0; i < n; ++i) {
    const bool active = flying_mask[i] == 0;
    fx[i] = active ? 0.0 : fx[i];
    fy[i] = active ? 0.0 : fy[i];
    fz[i] = active ? -mass[i] * gravity : fz[i];
    tx[i] = active ? 0.0 : tx[i];
    ty[i] = active ? 0.0 : ty[i];
    tz[i] = active ? 0.0 : tz[i];
  }
}

// F += q E on the active beads, the flying ones masked (as masked_kick)
__attribute__((noinline)) void masked_coulomb(
    std::size_t n, const double* __restrict flying_mask, const double* __restrict q, const double* __restrict ex,
    const double* __restrict ey, const double* __restrict ez, double* __restrict fx, double* __restrict fy,
    double* __restrict fz) {
  for (std::size_t i = 0; i < n; ++i) {
    const bool active = flying_mask[i] == 0;
    const double gx = fx[i] + q[i] * ex[i], gy = fy[i] + q[i] * ey[i], gz = fz[i] + q[i] * ez[i];
    fx[i] = active ? gx : fx[i];
    fy[i] = active ? gy : fy[i];
    fz[i] = active ? gz : fz[i];
  }
}

// The drift over every bead, the flying ones masked, with the active beads' survey for the step guards
// and whether one of them left its reach (`left`), in eight fixed lanes as the fixed path's drift (the
// survey's sum is only ever tested for being finite, so its order does not matter)
__attribute__((noinline)) DriftSurvey masked_drift(
    std::size_t n, const double* __restrict flying_mask, double h, double* __restrict x, double* __restrict y,
    double* __restrict z, const double* __restrict vx, const double* __restrict vy, const double* __restrict vz,
    const double* __restrict reach, const double* __restrict x0, const double* __restrict y0,
    const double* __restrict z0, double slack, bool& left) {
  constexpr std::size_t kLanes = 8;
  double sum[kLanes] = {}, low[kLanes], high[kLanes], radial[kLanes] = {}, out[kLanes] = {};
  for (std::size_t l = 0; l < kLanes; ++l) low[l] = HUGE_VAL, high[l] = -HUGE_VAL;
  auto one = [&](std::size_t i, std::size_t l) {
    const bool active = flying_mask[i] == 0;
    const double nx = x[i] + h * vx[i], ny = y[i] + h * vy[i], nz = z[i] + h * vz[i];
    x[i] = active ? nx : x[i];
    y[i] = active ? ny : y[i];
    z[i] = active ? nz : z[i];
    // a flying bead's entries stand in as values that change no lane: +0, +inf, −inf, 0, and no reach
    sum[l] += active ? (nx + ny + nz) + (vx[i] + vy[i] + vz[i]) : 0.0;
    const double zl = active ? nz : HUGE_VAL, zh = active ? nz : -HUGE_VAL;
    low[l] = zl < low[l] ? zl : low[l];
    high[l] = zh > high[l] ? zh : high[l];
    const double r2 = active ? nx * nx + ny * ny : 0.0;
    radial[l] = r2 > radial[l] ? r2 : radial[l];
    const double limit = reach[i] - slack;
    const double dx = nx - x0[i], dy = ny - y0[i], dz = nz - z0[i];
    const double limit2 = active ? limit * limit : HUGE_VAL;
    out[l] = dx * dx + dy * dy + dz * dz > limit2 ? 1.0 : out[l];
  };
  const std::size_t blocked = n - n % kLanes;
  for (std::size_t i0 = 0; i0 < blocked; i0 += kLanes)
    for (std::size_t l = 0; l < kLanes; ++l) one(i0 + l, l);
  for (std::size_t i = blocked; i < n; ++i) one(i, i - blocked);
  DriftSurvey s{0, HUGE_VAL, -HUGE_VAL, 0};
  left = false;
  for (std::size_t l = 0; l < kLanes; ++l) {
    s.finite_sum += sum[l];
    s.z_min = std::min(s.z_min, low[l]);
    s.z_max = std::max(s.z_max, high[l]);
    s.r2_max = std::max(s.r2_max, radial[l]);
    left = left | (out[l] != 0);
  }
  return s;
}

}  // namespace

void DemSystem::sync_view() const {
  settle_kick();
  if (!plan_.valid || !plan_.view_stale) return;
  const double steps = double(steps_ - plan_.flights_start);
  Beads& b = beads_;
  const std::size_t n = b.size();
  const FlightPlan& p = plan_;
  const double* f = p.flying.data();
  if (charging_) {
    const double* k = p.q_over_m.data();
    flight_axis(n, f, p.x0.data(), p.vx0.data(), p.ax.data(), p.jx.data(), k, Coefficients(p.moved_x), steps, dt_,
                b.x.data(), b.vx.data());
    flight_axis(n, f, p.y0.data(), p.vy0.data(), p.ay.data(), p.jy.data(), k, Coefficients(p.moved_y), steps, dt_,
                b.y.data(), b.vy.data());
    flight_axis(n, f, p.z0.data(), p.vz0.data(), p.az.data(), p.jz.data(), k, Coefficients(p.moved_z), steps, dt_,
                b.z.data(), b.vz.data());
  } else {
    flight_axis(n, f, p.x0.data(), p.vx0.data(), p.ax.data(), p.jx.data(), steps, dt_, b.x.data(), b.vx.data());
    flight_axis(n, f, p.y0.data(), p.vy0.data(), p.ay.data(), p.jy.data(), steps, dt_, b.y.data(), b.vy.data());
    flight_axis(n, f, p.z0.data(), p.vz0.data(), p.az.data(), p.jz.data(), steps, dt_, b.z.data(), b.vz.data());
  }
  plan_.view_stale = false;
}

namespace {

// One axis of the flights' restart (restart_flights): each flying bead brought to now on its closed form
// (as sync_view brings it, the field's changes' moments with it, written to the beads' view too), then a
// closed form from there, its acceleration taking q/m of the change of the field it follows, its rate the
// field's new slope, its moments zero. One pass, branch-free over all beads (active ones keep theirs), so
// that it vectorises (GCC 12 does so with a mask of doubles, not of chars).
void restart_axis(std::size_t n, const double* __restrict flying_mask, const double* __restrict q_over_m,
                  double held_steps, double dt, const double* __restrict base, const double* __restrict slope,
                  double steps, double* __restrict position, double* __restrict velocity,
                  double* __restrict x0, double* __restrict v0, double* __restrict a0, double* __restrict jerk,
                  double* __restrict e0, double* __restrict held_slope, std::vector<double>* moments) {
  const double tau = held_steps * dt, half_tau2 = 0.5 * tau * tau, sixth_tau3 = tau * tau * tau / 6;
  const double held2 = held_steps * held_steps, held3 = held2 * held_steps, dt2 = dt * dt, inv_dt = 1 / dt;
  double* __restrict c0 = moments[0].data(); double* __restrict c1 = moments[1].data();
  double* __restrict c2 = moments[2].data(); double* __restrict c3 = moments[3].data();
  for (std::size_t i = 0; i < n; ++i) {
    const bool flying = flying_mask[i] != 0;
    const double k = q_over_m[i];
    const double x = x0[i] + v0[i] * tau + a0[i] * half_tau2 + jerk[i] * sixth_tau3 +
                     moved_position(k, c0[i], c1[i], c2[i], c3[i], held_steps, held2, held3, dt2);
    const double v = v0[i] + a0[i] * tau + jerk[i] * half_tau2 + moved_velocity(k, c1[i], c2[i], c3[i], held_steps, held2, dt);
    const double e = base[i] + steps * slope[i];
    const double held = e0[i] + held_steps * held_slope[i];
    const double a = a0[i] + jerk[i] * tau + k * (e - held);
    position[i] = flying ? x : position[i];
    velocity[i] = flying ? v : velocity[i];
    a0[i] = flying ? a : a0[i];
    jerk[i] = flying ? k * slope[i] * inv_dt : jerk[i];
    x0[i] = flying ? x : x0[i];
    v0[i] = flying ? v : v0[i];
    e0[i] = flying ? e : e0[i];
    held_slope[i] = flying ? slope[i] : held_slope[i];
    c0[i] = 0;
    c1[i] = 0;
    c2[i] = 0;
    c3[i] = 0;
  }
}

}  // namespace

void DemSystem::follow_field() { plan_.other_changes = field_.changes() - field_.changes_in_moments(); }

void DemSystem::restart_flights() {
  const FieldSolver::Linear field = field_.linear(steps_);
  if (!field.base_x) return;
  Beads& b = beads_;
  FlightPlan& p = plan_;
  const std::size_t n = b.size();
  const double held_steps = double(steps_ - p.flights_start);
  const double* flying = p.flying.data();
  restart_axis(n, flying, p.q_over_m.data(), held_steps, dt_, field.base_x, field.slope_x, field.steps,
               b.x.data(), b.vx.data(), p.x0.data(), p.vx0.data(), p.ax.data(), p.jx.data(), p.ex0.data(),
               p.field_slope_x.data(), p.moved_x);
  restart_axis(n, flying, p.q_over_m.data(), held_steps, dt_, field.base_y, field.slope_y, field.steps,
               b.y.data(), b.vy.data(), p.y0.data(), p.vy0.data(), p.ay.data(), p.jy.data(), p.ey0.data(),
               p.field_slope_y.data(), p.moved_y);
  restart_axis(n, flying, p.q_over_m.data(), held_steps, dt_, field.base_z, field.slope_z, field.steps,
               b.z.data(), b.vz.data(), p.z0.data(), p.vz0.data(), p.az.data(), p.jz.data(), p.ez0.data(),
               p.field_slope_z.data(), p.moved_z);
  p.flights_start = steps_;
  follow_field();
  p.view_stale = false;  // (the restart brought every flight to now in the view)
  ++p.flight_restarts;
}

namespace {

// A flying bead's field `steps` steps into its flight, the one it steps with: its field at the flight's start
// moved on by the slope, and the field's changes since (P'')
inline void flight_field(const FlightPlan& p, std::size_t i, double steps, double& ex, double& ey, double& ez) {
  ex = p.ex0[i] + steps * p.field_slope_x[i] + Coefficients(p.moved_x).field(i, steps);
  ey = p.ey0[i] + steps * p.field_slope_y[i] + Coefficients(p.moved_y).field(i, steps);
  ez = p.ez0[i] + steps * p.field_slope_z[i] + Coefficients(p.moved_z).field(i, steps);
}

}  // namespace

void DemSystem::end_flights_before_forces() {
  sync_view();
  plan_.valid = false;
}

void DemSystem::end_flights() {
  sync_view();
  flying_forces_to_now();
  plan_.valid = false;
}

// A plan ended before its end (the mutable view, a new drive, a change of settings): the next plan
// starts from the beads' forces and field as they stand, but a flying bead's entries are still those of
// its flight's start. Its acceleration is now a0 + j τ + (q/m) P''(n) (the closed form's), its field
// E0 + n s + P''(n) (stepping_field's): both written back, as the plan's end would have computed them.
void DemSystem::flying_forces_to_now() {
  Beads& b = beads_;
  if (!flying_forces_of_now(b.fx, b.fy, b.fz)) return;
  const double steps = double(steps_ - plan_.flights_start);
  for (std::size_t i = 0; i < b.size(); ++i)
    if (plan_.flying[i] != 0) flight_field(plan_, i, steps, field_.ex[i], field_.ey[i], field_.ez[i]);
}

bool DemSystem::flying_forces_of_now(std::vector<double>& fx, std::vector<double>& fy, std::vector<double>& fz) const {
  const FlightPlan& p = plan_;
  const Beads& b = beads_;
  const std::size_t n = b.size();
  if (!p.valid || p.dense || !charging_ || p.ex0.size() != n || p.moved_x[0].size() != n) return false;
  const double steps = double(steps_ - p.flights_start), tau = steps * dt_;
  const Coefficients mx(p.moved_x), my(p.moved_y), mz(p.moved_z);
  for (std::size_t i = 0; i < n; ++i) {
    if (p.flying[i] == 0) continue;
    const double k = p.q_over_m[i];
    fx[i] = b.mass[i] * (p.ax[i] + p.jx[i] * tau + k * mx.field(i, steps));
    fy[i] = b.mass[i] * (p.ay[i] + p.jy[i] * tau + k * my.field(i, steps));
    fz[i] = b.mass[i] * (p.az[i] + p.jz[i] * tau + k * mz.field(i, steps));
  }
  return true;
}

void DemSystem::begin_flights() {
  Beads& b = beads_;
  const int n = static_cast<int>(b.size());
  FlightPlan& p = plan_;
  p.active.assign(n, 0);
  p.ax.resize(n);
  p.ay.resize(n);
  p.az.resize(n);
  p.jx.assign(n, 0.0);
  p.jy.assign(n, 0.0);
  p.jz.assign(n, 0.0);
  if (charging_) {
    p.q_over_m.resize(n);  // (a flying bead's charge does not change in flight)
    for (int i = 0; i < n; ++i) p.q_over_m[i] = b.charge[i] * b.inv_mass[i];
  }
  p.reach.resize(n);
  for (int i = 0; i < n; ++i) {
    p.ax[i] = b.fx[i] * b.inv_mass[i];
    p.ay[i] = b.fy[i] * b.inv_mass[i];
    p.az[i] = b.fz[i] * b.inv_mass[i];
  }
  if (charging_) {  // the jerk q/m dE/dt, from the field's slope per step (as the restarts read it)
    const FieldSolver::Linear field = field_.linear(steps_);
    if (field.base_x) {
      p.field_slope_x.assign(field.slope_x, field.slope_x + n);
      p.field_slope_y.assign(field.slope_y, field.slope_y + n);
      p.field_slope_z.assign(field.slope_z, field.slope_z + n);
    } else {  // the reference path, or before the field's first slope: E held
      for (auto* v : {&p.field_slope_x, &p.field_slope_y, &p.field_slope_z}) v->assign(n, 0.0);
    }
    for (int i = 0; i < n; ++i) {
      const double k = p.q_over_m[i] / dt_;
      p.jx[i] = k * p.field_slope_x[i];
      p.jy[i] = k * p.field_slope_y[i];
      p.jz[i] = k * p.field_slope_z[i];
    }
  }
  // Each bead's reach over τ. A bead in flight: its parabola, |v| τ + |a| τ²/2, a bound that holds. A bead
  // touching something: its acceleration is the contact's and lasts only the contact, so its reach takes
  // the speed a collision could leave it with instead (|v| reversed, plus twice the plate's speed) under
  // gravity and the field; should it move further, the plan ends there (step_block).
  const PlateBounds plate = plate_bounds(shaker_, plate_, time_);
  const double plate_speed = plate.speed();
  // (the plan's arrays: a step allocates nothing once they grew; the loops read them through __restrict
  // pointers, a store to a char array otherwise making the compiler reload every other array's pointer)
  p.touching.assign(n, 0);
  unsigned char* __restrict touching = p.touching.data();
  for (int w = 0; w < kWallCount; ++w) {
    const double* __restrict wall_area = wall_slots_.contact_area[w].data();
    for (int i = 0; i < n; ++i) touching[i] = touching[i] | (wall_area[i] != 0);
  }
  {
    const int pairs = static_cast<int>(neighbours_.pair_count());
    const double* __restrict area = neighbours_.slots.contact_area.data();
    const int* __restrict owner = neighbours_.owner.data();
    const int* __restrict nbr = neighbours_.neighbour.data();
    for (int k = 0; k < pairs; ++k)
      if (area[k] != 0) touching[owner[k]] = touching[nbr[k]] = 1;
  }
  p.v_bound.resize(n);
  p.a_bound.resize(n);
  double* __restrict v_bound = p.v_bound.data();
  double* __restrict a_bound = p.a_bound.data();
  double v_max = 0, a_max = 0;
  int touching_count = 0;
  const double* __restrict vx = b.vx.data(); const double* __restrict vy = b.vy.data();
  const double* __restrict vz = b.vz.data();
  const double* __restrict ax = p.ax.data(); const double* __restrict ay = p.ay.data();
  const double* __restrict az = p.az.data();
  {
    const double* __restrict charge = b.charge.data();
    const double* __restrict inv_mass = b.inv_mass.data();
    const double* __restrict fex = field_.ex.data(); const double* __restrict fey = field_.ey.data();
    const double* __restrict fez = field_.ez.data();
    const double* __restrict jx = p.jx.data(); const double* __restrict jy = p.jy.data();
    const double* __restrict jz = p.jz.data();
    const double steps = double(block_steps_);
    for (int i = 0; i < n; ++i) {
      const double v = norm(vx[i], vy[i], vz[i]);
      touching_count += touching[i];
      if (touching[i]) {
        v_bound[i] = 2 * v + 2 * plate_speed;
        const double q_over_m = std::fabs(charge[i]) * inv_mass[i];
        a_bound[i] = gravity_ + (charging_ ? q_over_m * norm(fex[i], fey[i], fez[i]) : 0.0);
      } else {  // (the jerk's part, |j| τ³/6, as |j| τ/3 in the acceleration: τ at most block_steps steps)
        v_bound[i] = v;
        a_bound[i] = norm(ax[i], ay[i], az[i]) + norm(jx[i], jy[i], jz[i]) * steps * dt_ / 3;
      }
      v_max = std::max(v_max, v_bound[i]);
      a_max = std::max(a_max, a_bound[i]);
    }
  }
  p.touching_count = touching_count;
  // the interval: the longest power of two up to block_steps over which the fastest bead stays within a
  // quarter of the skin (the neighbour list is looked at only between intervals), aligned on its multiples
  std::uint64_t length = static_cast<std::uint64_t>(block_steps_);
  auto bound = [&](double tau, double v, double a) { return kReachFactor * (v * tau + 0.5 * a * tau * tau) + kReachSlack; };
  while (length > 1 && bound(double(length) * dt_, v_max, a_max) > 0.25 * skin_) length /= 2;
  p.start = p.flights_start = steps_;
  follow_field();
  p.end = (steps_ / length + 1) * length;
  const double tau = double(p.end - p.start) * dt_;
  double reach_max = 0;
  double* __restrict reach = p.reach.data();
  for (int i = 0; i < n; ++i) {
    reach[i] = bound(tau, v_bound[i], a_bound[i]);
    reach_max = std::max(reach_max, reach[i]);
  }
  neighbours_.update(b, reach_max);  // the list must hold every pair that could touch before the next look

  // walls: a bead within its reach plus the box's travel of a wall, or still in contact with one
  const double travel = plate_travel(plate, plate_, tau);
  const double zp = plate_.displacement, lid_z = zp + box_.lid_height;
  const double* __restrict x = b.x.data();
  const double* __restrict y = b.y.data();
  const double* __restrict z = b.z.data();
  const double* __restrict radius = b.radius.data();
  unsigned char* __restrict active = p.active.data();
  const double box_radius = box_.radius;
  const bool lid = box_.lid_enabled;
  for (int i = 0; i < n; ++i) {
    const double ri = radius[i], wall_reach = reach[i] + travel;
    const double side_gap = box_radius - ri - std::sqrt(x[i] * x[i] + y[i] * y[i]);
    const bool near = (z[i] - ri - zp < wall_reach) | (side_gap < reach[i]) | (lid & (lid_z - z[i] - ri < wall_reach));
    active[i] = near | (touching[i] != 0);
  }
  // pairs: within the sum of their reaches, or still in contact (a spring to forget at its end)
  const int pairs = static_cast<int>(neighbours_.pair_count());
  const int* __restrict owner = neighbours_.owner.data();
  const int* __restrict nbr = neighbours_.neighbour.data();
  const double* __restrict area = neighbours_.slots.contact_area.data();
  p.pair_slots.clear();
  for (int k = 0; k < pairs; ++k) {
    const int i = owner[k], j = nbr[k];
    const double gap = norm(x[j] - x[i], y[j] - y[i], z[j] - z[i]) - radius[i] - radius[j];
    if (gap < reach[i] + reach[j] || area[k] != 0) {
      active[i] = active[j] = 1;
      p.pair_slots.push_back(k);
    }
  }
  // most beads active (a charged bed pressed on the side wall): every bead steps as on the fixed path,
  // whose whole-bed loops cost less than the active list's; the plan still ends at `end`, where the next
  // one decides again
  int active_count = 0;
  for (int i = 0; i < n; ++i) active_count += active[i];
  p.dense = block_dense_share_ > 0 && n > 0 && double(active_count) >= block_dense_share_ * double(n);
  p.masked =
      !p.dense && block_masked_share_ > 0 && n > 0 && double(active_count) >= block_masked_share_ * double(n);
  p.active_beads.clear();
  p.active_beads.reserve(n);  // (once: the most active plan may come late in a run)
  p.valid = true;
  p.view_stale = false;
  ++p.plans;
  if (p.dense) {  // no flights: their start, the active list and the survey are not needed
    std::fill(active, active + n, 1);
    ++p.dense_plans;
    return;
  }
  p.masked_plans += p.masked;
  // the flights' start: every bead as it is now, in the field it is in
  p.x0.assign(b.x.begin(), b.x.end());
  p.y0.assign(b.y.begin(), b.y.end());
  p.z0.assign(b.z.begin(), b.z.end());
  p.vx0.assign(b.vx.begin(), b.vx.end());
  p.vy0.assign(b.vy.begin(), b.vy.end());
  p.vz0.assign(b.vz.begin(), b.vz.end());
  if (charging_) {
    p.ex0.assign(field_.ex.begin(), field_.ex.end());
    p.ey0.assign(field_.ey.begin(), field_.ey.end());
    p.ez0.assign(field_.ez.begin(), field_.ez.end());
    for (auto* m : {p.moved_x, p.moved_y, p.moved_z})
      for (int c = 0; c < 4; ++c) m[c].assign(n, 0.0);
  }
  p.flying.resize(n);
  double* __restrict flying_mask = p.flying.data();
  DriftSurvey flying{0, HUGE_VAL, -HUGE_VAL, 0};
  for (int i = 0; i < n; ++i) {
    flying_mask[i] = active[i] ? 0.0 : 1.0;
    if (active[i]) {
      p.active_beads.push_back(i);
      continue;
    }
    flying.finite_sum += (x[i] + y[i] + z[i]) + (vx[i] + vy[i] + vz[i]) + (ax[i] + ay[i] + az[i]);
    flying.z_min = std::min(flying.z_min, z[i]);
    flying.z_max = std::max(flying.z_max, z[i]);
    flying.r2_max = std::max(flying.r2_max, x[i] * x[i] + y[i] * y[i]);
  }
  p.flying_survey = flying;
}

FieldSolver::MovedMoments DemSystem::flight_moments() {
  FlightPlan& p = plan_;
  FieldSolver::MovedMoments m;
  m.steps = double(steps_ - p.flights_start);
  for (int c = 0; c < 4; ++c) {
    m.x[c] = p.moved_x[c].data();
    m.y[c] = p.moved_y[c].data();
    m.z[c] = p.moved_z[c].data();
  }
  return m;
}

void DemSystem::active_forces() {
  deepest_ = DeepestContact();
  Beads& b = beads_;
  const int* act = plan_.active_beads.data();
  const int na = static_cast<int>(plan_.active_beads.size());
  // §4: E at the active beads moves on in time as on the fixed path (a contact partner's field in it is
  // taken out at the contact, as it stands now); the flying beads hold theirs
  if (charging_) {
    // (the flying beads' entries are where their flight began; their flights take the moved charges'
    // field from this step on, by its moments)
    const FieldSolver::MovedMoments moments = flight_moments();
    field_.add_moved_charges_of(b, act, na, steps_, &moments);
    field_.extrapolate_some(act, na, steps_);
  }
  if (plan_.masked)  // §1
    masked_gravity(b.size(), plan_.flying.data(), gravity_, b.mass.data(), b.fx.data(), b.fy.data(), b.fz.data(),
                   b.tx.data(), b.ty.data(), b.tz.data());
  else for (int c = 0; c < na; ++c) {
    const int i = act[c];
    b.fx[i] = 0;
    b.fy[i] = 0;
    b.fz[i] = -b.mass[i] * gravity_;
    b.tx[i] = b.ty[i] = b.tz[i] = 0;
  }
  // §2 and §5–6: the pairs that may touch in this interval, through the same pair loop
  pair_contacts(plan_.pair_slots.data(), static_cast<int>(plan_.pair_slots.size()));
  wall_contacts(act, na);
  if (!charging_) return;
  // §4: F = q E, the charges of now
  const double* q = b.charge.data();
  if (plan_.masked && !field_.applied_active()) {
    masked_coulomb(b.size(), plan_.flying.data(), q, field_.ex.data(), field_.ey.data(), field_.ez.data(),
                   b.fx.data(), b.fy.data(), b.fz.data());
    return;
  }
  for (int c = 0; c < na; ++c) {
    const int i = act[c];
    b.fx[i] += q[i] * field_.ex[i];
    b.fy[i] += q[i] * field_.ey[i];
    b.fz[i] += q[i] * field_.ez[i];
    if (field_.applied_active()) {
      double ax = 0, ay = 0, az = 0;
      add_applied_field(b.x[i], b.y[i], b.z[i], ax, ay, az);
      b.fx[i] += q[i] * ax;
      b.fy[i] += q[i] * ay;
      b.fz[i] += q[i] * az;
    }
  }
}

void DemSystem::step_block() {
  if (!(plan_.valid && plan_.dense)) settle_kick();  // (a dense plan's steps are the fixed path's)
  if (!lists_current_) reset_contacts();
  if (!forces_current_) {
    end_flights_before_forces();
    plate_ = shaker_.at(time_);  // the drive may have changed since the last step
    compute_forces();
  }
  // a restored or newly charging system may have no field yet: this step's forces came with the state
  if (charging_ && field_.ex.size() != beads_.size()) field_.update(beads_, steps_);
  if (!plan_.valid) begin_flights();
  if (plan_.dense) {  // the whole bed, as the fixed stepper steps it, to the plan's end
    step_fixed();
    plan_.count_step(beads_.size(), beads_.size());
    if (steps_ >= plan_.end) plan_.valid = false;
    return;
  }
  Beads& b = beads_;
  const int* act = plan_.active_beads.data();
  const int na = static_cast<int>(plan_.active_beads.size());
  const double half = 0.5 * dt_;
  const std::size_t n = b.size();
  auto kick = [&] {
    if (plan_.masked) {
      masked_kick(n, plan_.flying.data(), half, b.inv_mass.data(), b.inv_inertia.data(), b.fx.data(), b.fy.data(),
                  b.fz.data(), b.tx.data(), b.ty.data(), b.tz.data(), b.vx.data(), b.vy.data(), b.vz.data(),
                  b.wx.data(), b.wy.data(), b.wz.data());
      return;
    }
    for (int c = 0; c < na; ++c) {
      const int i = act[c];
      const double a = half * b.inv_mass[i], w = half * b.inv_inertia[i];
      b.vx[i] += a * b.fx[i];
      b.vy[i] += a * b.fy[i];
      b.vz[i] += a * b.fz[i];
      b.wx[i] += w * b.tx[i];
      b.wy[i] += w * b.ty[i];
      b.wz[i] += w * b.tz[i];
    }
  };
  kick();
  // drift, the survey of the active beads for the step guards, and whether one left its reach
  DriftSurvey s{0, HUGE_VAL, -HUGE_VAL, 0};
  bool left_reach = false;
  if (plan_.masked)
    s = masked_drift(n, plan_.flying.data(), dt_, b.x.data(), b.y.data(), b.z.data(), b.vx.data(), b.vy.data(),
                     b.vz.data(), plan_.reach.data(), plan_.x0.data(), plan_.y0.data(), plan_.z0.data(), kStepSlack,
                     left_reach);
  else for (int c = 0; c < na; ++c) {
    const int i = act[c];
    b.x[i] += dt_ * b.vx[i];
    b.y[i] += dt_ * b.vy[i];
    b.z[i] += dt_ * b.vz[i];
    s.finite_sum += (b.x[i] + b.y[i] + b.z[i]) + (b.vx[i] + b.vy[i] + b.vz[i]);
    s.z_min = std::min(s.z_min, b.z[i]);
    s.z_max = std::max(s.z_max, b.z[i]);
    s.r2_max = std::max(s.r2_max, b.x[i] * b.x[i] + b.y[i] * b.y[i]);
    const double limit = plan_.reach[i] - kStepSlack;
    const double dx = b.x[i] - plan_.x0[i], dy = b.y[i] - plan_.y0[i], dz = b.z[i] - plan_.z0[i];
    left_reach |= dx * dx + dy * dy + dz * dz > limit * limit;
  }
  merge(s, plan_.flying_survey);
  survey_ = s;
  ++steps_;
  survey_step_ = steps_;
  time_ += dt_;
  plate_ = shaker_.at(time_);  // §3: the box moves with the plate
  plan_.count_step(static_cast<std::size_t>(na), b.size());
  plan_.view_stale = na < static_cast<int>(b.size());
  // §4: the field's extrapolation holds while the beads follow it; once the active beads have left it
  // (an impact reverses a bead within a few steps), the fixed path would sum the field anew at this step,
  // and so does the block stepper: the interval ends, and with it the flying beads' held field
  bool field_left = charging_ && field_.left_extrapolation(b, act, na, steps_);
  if (field_left && steps_ < plan_.end && !left_reach) {
    // a few active beads off their lines (an impact) are put on new ones in the field, their rows and
    // columns made anew over every bead where it is now: the active beads step with that field at once,
    // the flying beads take it at the interval's end; more than a few, and the interval ends here
    sync_view();
    const FieldSolver::MovedMoments moments = flight_moments();
    if (field_.rebase_between_updates(b, steps_, &moments)) {
      field_left = false;
      ++plan_.field_rebases;
    }
  }
  if (steps_ >= plan_.end || left_reach || field_left) {
    // the interval ends: every bead to now, then the forces of all as the fixed path computes them (the
    // field updated as at every fixed step: summed anew when due), the second half kick for the active
    // beads alone (a flying bead's closed-form velocity is already the whole step's)
    if (steps_ < plan_.end) ++plan_.early_ends;
    if (field_left && steps_ < plan_.end) ++plan_.field_ends;
    end_flights_before_forces();
    neighbours_.update(b);
    compute_forces();
    kick();
    return;
  }
  active_forces();
  // the flights take the field's changes by their moments, with no restart (restarting every flight at each
  // moved charge, a contact moving charge at each of its steps, had been 13% of the 8 g bed's time; at each
  // riding charge, 30% with re-basing on); a change that did not go there restarts them under the new field
  if (charging_ && field_.changes() - field_.changes_in_moments() != plan_.other_changes) restart_flights();
  kick();
}

void DemSystem::stepping_field(std::vector<double>& ex, std::vector<double>& ey, std::vector<double>& ez) const {
  ex = field_.ex;
  ey = field_.ey;
  ez = field_.ez;
  if (!plan_.valid || !charging_ || plan_.ex0.size() != ex.size()) return;
  const double steps = double(steps_ - plan_.flights_start);
  for (std::size_t i = 0; i < ex.size(); ++i) {
    if (plan_.active[i]) continue;
    flight_field(plan_, i, steps, ex[i], ey[i], ez[i]);
  }
}

}  // namespace tribo
