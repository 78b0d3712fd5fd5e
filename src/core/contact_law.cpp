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

}  // namespace tribo
