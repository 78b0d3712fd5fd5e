// The contact (docs/model.md §2, §5): its geometry, relative motion and area, and the cell grid that
// finds the candidates.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/cell_grid.h"
#include "core/contact.h"

namespace tribo {
namespace {

Beads two_beads(double ri, double rj, double distance) {
  Beads b;
  b.add(0.001, -0.002, 0.003, ri, 2500);
  b.add(0.001 + distance * 0.6, -0.002 + distance * 0.8, 0.003, rj, 2500);
  return b;
}

TEST(ContactTest, AreaAndContactPointFollowTheModel) {
  const double ri = 1e-3, rj = 0.6e-3, overlap = 2e-6;
  Beads b = two_beads(ri, rj, ri + rj - overlap);
  const double dx = b.x[1] - b.x[0], dy = b.y[1] - b.y[0], dz = b.z[1] - b.z[0];
  const Contact c = bead_contact(b, 0, 1, dx, dy, dz, std::sqrt(dx * dx + dy * dy + dz * dz));
  EXPECT_NEAR(c.overlap, overlap, 1e-15);
  // S = π R* δ with R* = 2/(1/R_i + 1/R_j)
  EXPECT_NEAR(c.area(), M_PI * 2 / (1 / ri + 1 / rj) * overlap, 1e-20);
  // c = x_i + (R_i − δ/2) n̂: the middle of the overlap along the line of centres
  double cx, cy, cz;
  c.point(b, 0, cx, cy, cz);
  const double from_i = std::hypot(cx - b.x[0], cy - b.y[0], cz - b.z[0]);
  const double from_j = std::hypot(cx - b.x[1], cy - b.y[1], cz - b.z[1]);
  EXPECT_NEAR(from_i, ri - overlap / 2, 1e-15);
  EXPECT_NEAR(from_j, rj - overlap / 2, 1e-15);
  EXPECT_NEAR(c.nx, 0.6, 1e-12);
  EXPECT_NEAR(c.ny, 0.8, 1e-12);
  // a wall: R* = 2 R_i whatever the wall's curvature in the contact law
  const Contact w = wall_contact(b, 0, overlap, 0, 0, -1, 0.0, -0.025);
  EXPECT_NEAR(w.area(), M_PI * 2 * ri * overlap, 1e-20);
  EXPECT_NEAR(w.radius_eff, ri * -0.025 / (ri - 0.025), 1e-15);
}

TEST(ContactTest, BeadsRollingAsOneRigidBodyHaveNoSlipAtTheContact) {
  // two touching beads turning together about an axis: the contact points move together
  const double ri = 1e-3, rj = 1.3e-3;
  Beads b = two_beads(ri, rj, ri + rj);
  const double omega[3] = {3.0, -7.0, 11.0};  // rad/s
  for (int k = 0; k < 2; ++k) {
    b.wx[k] = omega[0], b.wy[k] = omega[1], b.wz[k] = omega[2];
    b.vx[k] = omega[1] * b.z[k] - omega[2] * b.y[k];  // v = Ω × x
    b.vy[k] = omega[2] * b.x[k] - omega[0] * b.z[k];
    b.vz[k] = omega[0] * b.y[k] - omega[1] * b.x[k];
  }
  const double dx = b.x[1] - b.x[0], dy = b.y[1] - b.y[0], dz = b.z[1] - b.z[0];
  const Contact c = bead_contact(b, 0, 1, dx, dy, dz, std::sqrt(dx * dx + dy * dy + dz * dz));
  EXPECT_NEAR(std::hypot(c.rvx, c.rvy, c.rvz), 0.0, 1e-12);
  // and a bead moving toward a plate under it approaches at its speed plus the plate's
  b.vz[0] = -0.3;
  b.wx[0] = b.wy[0] = b.wz[0] = 0;
  b.vx[0] = b.vy[0] = 0;
  const Contact w = wall_contact(b, 0, 1e-7, 0, 0, -1, 0.2, 0.0);
  EXPECT_NEAR(w.approach_speed(), 0.5, 1e-15);
}

TEST(CellGridTest, EveryBeadSitsInTheCellOfItsPositionInIndexOrder) {
  std::mt19937 random(4);
  std::uniform_real_distribution<double> u(-0.012, 0.012);
  std::vector<double> x(500), y(500), z(500);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = u(random), y[i] = u(random), z[i] = u(random) + 0.01;
  x[7] = 1.0;  // far outside: clamped into a border cell
  const double origin[3] = {-0.01, -0.01, 0.0}, h = 0.004;
  const int dims[3] = {5, 5, 6};
  CellGrid grid;
  grid.bin(x.data(), y.data(), z.data(), x.size(), origin, h, dims);
  std::vector<int> seen(x.size(), 0);
  for (int cell = 0; cell < grid.cells(); ++cell) {
    int cx, cy, cz;
    grid.coordinates(cell, cx, cy, cz);
    ASSERT_EQ(grid.cell(cx, cy, cz), cell);
    for (int k = grid.begin(cell); k < grid.end(cell); ++k) {
      const int i = grid.bead_at(k);
      ++seen[i];
      EXPECT_EQ(grid.cell_of(i), cell);
      if (k > grid.begin(cell)) {
        EXPECT_LT(grid.bead_at(k - 1), i) << "ascending index within a cell";
      }
      const double p[3] = {x[i], y[i], z[i]};
      const int at[3] = {cx, cy, cz};
      for (int d = 0; d < 3; ++d) {
        const int expected = std::min(std::max(int(std::floor((p[d] - origin[d]) / h)), 0), dims[d] - 1);
        EXPECT_EQ(at[d], expected) << "bead " << i << " axis " << d;
      }
    }
  }
  for (int count : seen) EXPECT_EQ(count, 1);
}

}  // namespace
}  // namespace tribo
