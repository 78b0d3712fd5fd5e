#include "core/applied_field.h"

#include <algorithm>
#include <cmath>

#include "core/charging.h"

namespace tribo {
namespace {

// Field of a ring of radius a (unit charge, k = 1) at (r, z): E = −∇V with
// V = (2/π) K(k)/√((a+r)² + z²), k² = 4ar/((a+r)² + z²).
void ring_field(double a, double r, double z, double& er, double& ez) {
  const double s2 = (a + r) * (a + r) + z * z, s = std::sqrt(s2), d2 = (a - r) * (a - r) + z * z;
  if (r < 1e-12) {  // on the axis: K = E = π/2, no radial part
    er = 0;
    ez = z / (s2 * s);
    return;
  }
  const double k = std::min(std::sqrt(4 * a * r / s2), 1 - 1e-15);
  const double big_k = std::comp_ellint_1(k), big_e = std::comp_ellint_2(k);
  ez = 2 / M_PI * z * big_e / (d2 * s);
  er = 1 / (M_PI * r * s) * (big_k - (a * a - r * r + z * z) / d2 * big_e);
}

// 8-point Gauss–Legendre on [-1, 1]
constexpr double kNodes[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                              0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
constexpr double kWeights[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                                0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};

const DiscField& shared_disc() {
  static const DiscField table;  // built once, on the first run that asks for the plate field
  return table;
}

}  // namespace

void DiscField::integrate(double rho, double zeta, double& radial, double& axial) {
  // E/(σ/2ε0) = ∫_0^1 a · ring(a) da (disc radius 1; σ 2πa da k = σ a da/(2ε0)). The ring field peaks
  // (logarithmically as ζ → 0) at a = ρ: panels are graded geometrically toward it from both sides.
  radial = axial = 0;
  auto panel = [&](double lo, double hi) {
    const double mid = (lo + hi) / 2, half = (hi - lo) / 2;
    for (int q = 0; q < 8; ++q) {
      const double a = mid + half * kNodes[q];
      double er, ez;
      ring_field(a, rho, zeta, er, ez);
      radial += kWeights[q] * half * a * er;
      axial += kWeights[q] * half * a * ez;
    }
  };
  auto graded = [&](double from, double toward) {  // panels from `from` to the peak at `toward`
    const double length = std::fabs(toward - from);
    if (length <= 0) return;
    const double sign = toward > from ? 1 : -1, floor = std::max(zeta, 1e-9) * 0.25;
    double gap = length;  // distance left to the peak
    while (gap > floor) {
      const double next = gap * 0.6;
      panel(std::min(toward - sign * gap, toward - sign * next), std::max(toward - sign * gap, toward - sign * next));
      gap = next;
    }
    panel(std::min(toward - sign * gap, toward), std::max(toward - sign * gap, toward));
  };
  const double peak = std::min(rho, 1.0);
  graded(0.0, peak);
  if (peak < 1) graded(1.0, peak);
}

DiscField::DiscField() : radial_(kRho * kS), axial_(kRho * kS) {
  for (int is = 0; is < kS; ++is) {
    const double s = kSMax * is / (kS - 1), zeta = std::max(s * s, 1e-6);
    for (int ir = 0; ir < kRho; ++ir) {
      const double rho = kRhoMax * ir / (kRho - 1);
      integrate(rho, zeta, radial_[is * kRho + ir], axial_[is * kRho + ir]);
    }
  }
}

void DiscField::at(double rho, double zeta, double& radial, double& axial) const {
  const double sign = zeta < 0 ? -1 : 1;
  zeta = std::fabs(zeta);
  const double s = std::sqrt(zeta);
  if (rho > kRhoMax || s > kSMax) {  // far: the disc's whole charge π R² σ at its centre, in σ/(2ε0)
    const double d2 = rho * rho + zeta * zeta, d = std::sqrt(d2), scale = 0.5 / (d2 * d);
    radial = rho * scale;
    axial = sign * zeta * scale;
    return;
  }
  const double fr = rho / kRhoMax * (kRho - 1), fs = s / kSMax * (kS - 1);
  const int ir = std::min(static_cast<int>(fr), kRho - 2), is = std::min(static_cast<int>(fs), kS - 2);
  const double wr = fr - ir, ws = fs - is;
  auto lerp = [&](const std::vector<double>& t) {
    const double* row0 = &t[is * kRho + ir];
    const double* row1 = row0 + kRho;
    return (1 - ws) * ((1 - wr) * row0[0] + wr * row0[1]) + ws * ((1 - wr) * row1[0] + wr * row1[1]);
  };
  radial = lerp(radial_);
  axial = sign * lerp(axial_);
}

void AppliedField::configure(bool plate_disc, const std::array<double, 3>& external, double disc_radius) {
  plate_disc_ = plate_disc;
  external_ = external;
  disc_radius_ = disc_radius;
  active_ = plate_disc || external[0] != 0 || external[1] != 0 || external[2] != 0;
  if (plate_disc_) disc_ = &shared_disc();
}

void AppliedField::add(double x, double y, double z, double plate_z, double plate_charge, double& ex, double& ey,
                       double& ez) const {
  ex += external_[0];
  ey += external_[1];
  ez += external_[2];
  if (!plate_disc_ || plate_charge == 0) return;
  const double r = std::sqrt(x * x + y * y), sigma = plate_charge / (M_PI * disc_radius_ * disc_radius_);
  double radial, axial;
  disc_->at(r / disc_radius_, (z - plate_z) / disc_radius_, radial, axial);
  const double unit = sigma / (2 * kVacuumPermittivity);  // V/m
  ez += unit * axial;
  if (r > 0) {
    ex += unit * radial * x / r;
    ey += unit * radial * y / r;
  }
}

}  // namespace tribo
