#include "core/contact_law.h"

#include <cmath>
#include <map>
#include <mutex>

namespace tribo {

double restitution_for_damping(double alpha) {
  // RK4 on u'' = −max(0, u^{3/2} + α u^{1/4} u'), from u = 0, u' = 1 until u returns to 0.
  auto accel = [alpha](double u, double du) {
    if (u <= 0) return 0.0;
    const double f = u * std::sqrt(u) + alpha * std::sqrt(std::sqrt(u)) * du;
    return f > 0 ? -f : 0.0;
  };
  const double h = 2e-4;  // the impact lasts about 3.2 scaled time units
  double u = 0, du = 1;
  for (int step = 0; step < 10000000; ++step) {
    const double k1u = du, k1v = accel(u, du);
    const double k2u = du + 0.5 * h * k1v, k2v = accel(u + 0.5 * h * k1u, du + 0.5 * h * k1v);
    const double k3u = du + 0.5 * h * k2v, k3v = accel(u + 0.5 * h * k2u, du + 0.5 * h * k2v);
    const double k4u = du + h * k3v, k4v = accel(u + h * k3u, du + h * k3v);
    u += h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
    du += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (u <= 0 && du < 0) return -du;
    if (du <= 0 && accel(u, du) == 0) return -du;  // force gone while separating: free flight out
  }
  return 0;  // fully damped: never comes back
}

double damping_for_restitution(double restitution) {
  if (restitution >= 1.0) return 0.0;
  static std::mutex mutex;
  static std::map<double, double> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(restitution);
  if (it != cache.end()) return it->second;
  double lo = 0, hi = 20;  // restitution falls monotonically with α
  for (int iteration = 0; iteration < 60; ++iteration) {
    const double mid = 0.5 * (lo + hi);
    (restitution_for_damping(mid) > restitution ? lo : hi) = mid;
  }
  const double alpha = 0.5 * (lo + hi);
  cache[restitution] = alpha;
  return alpha;
}


void ContactBatch::reserve(std::size_t n) {
  for (std::vector<double>* v : {&overlap, &nx, &ny, &nz, &vx, &vy, &vz, &radius_eff, &mass_eff, &xi_x, &xi_y, &xi_z,
                                 &fx, &fy, &fz, &tangential_x, &tangential_y, &tangential_z, &normal_force})
    if (v->size() < n + kLanes) v->resize(n + kLanes);  // (and room for solve's padding)
}

namespace {

// ContactBatch::solve's loop, on plain pointers (on the members, GCC 12 would not vectorise it)
void solve_lanes(int count, const ContactConstants& constants, double dt, const double* __restrict d,
                 const double* __restrict ux, const double* __restrict uy, const double* __restrict uz,
                 const double* __restrict rvx, const double* __restrict rvy, const double* __restrict rvz,
                 const double* __restrict r, const double* __restrict m, double* __restrict sx,
                 double* __restrict sy, double* __restrict sz, double* __restrict ox, double* __restrict oy,
                 double* __restrict oz, double* __restrict tx, double* __restrict ty, double* __restrict tz,
                 double* __restrict fn) {
  // the constants and the spring as locals of each lane: the vectoriser takes neither through a reference
  const double youngs = constants.youngs_eff, shear = constants.shear_eff, alpha = constants.damping_alpha,
               friction = constants.friction;
  for (int k = 0; k < count; ++k) {
    const ContactConstants c{youngs, shear, alpha, friction};
    double spring_x = sx[k], spring_y = sy[k], spring_z = sz[k];
    const ContactForce f = hertz_mindlin(d[k], ux[k], uy[k], uz[k], rvx[k], rvy[k], rvz[k], r[k], m[k], c, dt,
                                         spring_x, spring_y, spring_z);
    sx[k] = spring_x; sy[k] = spring_y; sz[k] = spring_z;
    ox[k] = f.fx; oy[k] = f.fy; oz[k] = f.fz;
    tx[k] = f.tangential_x; ty[k] = f.tangential_y; tz[k] = f.tangential_z;
    fn[k] = f.normal_force;
  }
}

}  // namespace

void ContactBatch::solve(const ContactConstants& constants, double dt) {
  // Every contact through the loop's vector body: the batch padded to whole lanes with contacts that
  // exert nothing (δ = 0, at rest, no spring). The scalar remainder loop fuses some products into FMAs
  // differently from the body: a contact's force would otherwise depend, in its last bit, on its place in
  // the batch (1% of them did), that is on which other beads touch a wall at that step.
  const int padded = (size + kLanes - 1) / kLanes * kLanes;
  for (int k = size; k < padded; ++k) {
    overlap[k] = 0; nx[k] = 0; ny[k] = 0; nz[k] = 1; vx[k] = 0; vy[k] = 0; vz[k] = 0;
    radius_eff[k] = 0; mass_eff[k] = 0; xi_x[k] = 0; xi_y[k] = 0; xi_z[k] = 0;
  }
  solve_lanes(padded, constants, dt, overlap.data(), nx.data(), ny.data(), nz.data(), vx.data(), vy.data(), vz.data(),
              radius_eff.data(), mass_eff.data(), xi_x.data(), xi_y.data(), xi_z.data(), fx.data(), fy.data(),
              fz.data(), tangential_x.data(), tangential_y.data(), tangential_z.data(), normal_force.data());
}

}  // namespace tribo
