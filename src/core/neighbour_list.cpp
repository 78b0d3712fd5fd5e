#include "core/neighbour_list.h"

#include <algorithm>
#include <cmath>

namespace tribo {

void PairSlots::resize(std::size_t n) {
  for (auto* v : {&xi_x, &xi_y, &xi_z, &contact_area}) {
    if (n > v->capacity()) v->reserve(n + n / 2);  // headroom: rebuilds rarely allocate
    v->resize(n);
  }
}

void PairSlots::copy_slot(const PairSlots& o, std::size_t from, std::size_t to) {
  xi_x[to] = o.xi_x[from];
  xi_y[to] = o.xi_y[from];
  xi_z[to] = o.xi_z[from];
  contact_area[to] = o.contact_area[from];
}

void PairSlots::clear_slot(std::size_t to) {
  xi_x[to] = xi_y[to] = xi_z[to] = 0;
  contact_area[to] = 0;
}

namespace {

// the largest squared displacement (m²) of a bead since the build at (x0, y0, z0): eight fixed lanes, as a
// max needs to vectorise (one running std::max is a chain GCC keeps scalar); the same maximum either way
double largest_move2(std::size_t n, const double* __restrict x, const double* __restrict y,
                     const double* __restrict z, const double* __restrict x0, const double* __restrict y0,
                     const double* __restrict z0) {
  constexpr std::size_t kLanes = 8;
  double lane[kLanes] = {};
  auto one = [&](std::size_t i, std::size_t l) {
    const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
    const double d2 = dx * dx + dy * dy + dz * dz;
    lane[l] = d2 > lane[l] ? d2 : lane[l];
  };
  const std::size_t blocked = n - n % kLanes;
  for (std::size_t i0 = 0; i0 < blocked; i0 += kLanes)
    for (std::size_t l = 0; l < kLanes; ++l) one(i0 + l, l);
  for (std::size_t i = blocked; i < n; ++i) one(i, i - blocked);
  double largest = 0;
  for (double d2 : lane) largest = std::max(largest, d2);
  return largest;
}

}  // namespace

void NeighbourList::configure(double max_radius, double skin, double box_radius) {
  cutoff_ = 2 * max_radius + skin;
  skin_ = skin;
  box_radius_ = box_radius;
}

bool NeighbourList::update(const Beads& b, double margin) {
  const std::size_t n = b.size();
  if (x0_.size() != n) {
    rebuild(b);
    return true;
  }
  const double max_d2 = largest_move2(n, b.x.data(), b.y.data(), b.z.data(), x0_.data(), y0_.data(), z0_.data());
  const double allowed = 0.5 * skin_ - margin;
  if (allowed > 0 && max_d2 <= allowed * allowed) return false;
  rebuild(b);
  return true;
}

void NeighbourList::rebuild(const Beads& b) {
  ++builds_;
  const int n = static_cast<int>(b.size());
  x0_ = b.x;
  y0_ = b.y;
  z0_ = b.z;

  // Grid over the box in x, y and over the beads' extent in z; indices are clamped, so a bead far
  // out lands in a border cell and stays correct (only slower).
  double zmin = 0, zmax = 0;
  if (n > 0) {
    zmin = *std::min_element(b.z.begin(), b.z.end());
    zmax = *std::max_element(b.z.begin(), b.z.end());
  }
  const double lo = -box_radius_ - cutoff_;
  const int nxy = std::max(1, static_cast<int>(std::floor(2 * (box_radius_ + cutoff_) / cutoff_)));
  const double layers = std::floor((zmax - zmin) / cutoff_);  // clamped before the cast (a bead far out)
  const int nz = !(layers < 4095) ? 4096 : std::max(1, static_cast<int>(layers) + 1);  // NaN: the most
  const int cells = nxy * nxy * nz;
  // headroom so that a bed that rises or a list that grows rarely allocates during a run
  if (static_cast<std::size_t>(cells + 1) > grid_.cell_capacity()) {
    const std::size_t room = 2 * cells + 64 * nxy * nxy;
    grid_.reserve(room, n);
    old_first_.reserve(room);
    first.reserve(room);
  }
  if (neighbour.capacity() < 16 * static_cast<std::size_t>(n)) {
    neighbour.reserve(16 * static_cast<std::size_t>(n));
    old_neighbour_.reserve(16 * static_cast<std::size_t>(n));
  }
  const double origin[3] = {lo, lo, zmin};
  const int dims[3] = {nxy, nxy, nz};
  grid_.bin(b.x.data(), b.y.data(), b.z.data(), n, origin, cutoff_, dims);

  // keep the old list to carry the contact state over
  std::swap(old_first_, first);
  std::swap(old_neighbour_, neighbour);
  std::swap(old_slots_, slots);

  first.resize(n + 1);
  neighbour.clear();
  const double cut2 = cutoff_ * cutoff_;
  for (int i = 0; i < n; ++i) {
    first[i] = static_cast<int>(neighbour.size());
    int cx, cy, cz;
    grid_.coordinates(grid_.cell_of(i), cx, cy, cz);
    for (int dz = -1; dz <= 1; ++dz) {
      const int zz = cz + dz;
      if (zz < 0 || zz >= nz) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int yy = cy + dy;
        if (yy < 0 || yy >= nxy) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = cx + dx;
          if (xx < 0 || xx >= nxy) continue;
          const int cell = grid_.cell(xx, yy, zz);
          for (int k = grid_.begin(cell); k < grid_.end(cell); ++k) {
            const int j = grid_.bead_at(k);
            if (j <= i) continue;
            const double rx = b.x[j] - b.x[i], ry = b.y[j] - b.y[i], rz = b.z[j] - b.z[i];
            if (rx * rx + ry * ry + rz * rz < cut2) {
              if (neighbour.size() == neighbour.capacity()) neighbour.reserve(2 * neighbour.size());
              neighbour.push_back(j);
            }
          }
        }
      }
    }
    std::sort(neighbour.begin() + first[i], neighbour.end());
  }
  first[n] = static_cast<int>(neighbour.size());
  if (owner.capacity() < neighbour.capacity()) owner.reserve(neighbour.capacity());
  owner.resize(neighbour.size());
  for (int i = 0; i < n; ++i)
    for (int k = first[i]; k < first[i + 1]; ++k) owner[k] = i;

  // carry the per-pair state: both lists are sorted per i, so one merge pass finds the survivors
  slots.resize(neighbour.size());
  const bool have_old = static_cast<int>(old_first_.size()) == n + 1;
  for (int i = 0; i < n; ++i) {
    int k_old = have_old ? old_first_[i] : 0;
    const int k_old_end = have_old ? old_first_[i + 1] : 0;
    for (int k = first[i]; k < first[i + 1]; ++k) {
      const int j = neighbour[k];
      while (k_old < k_old_end && old_neighbour_[k_old] < j) ++k_old;
      if (k_old < k_old_end && old_neighbour_[k_old] == j)
        slots.copy_slot(old_slots_, k_old, k);
      else
        slots.clear_slot(k);
    }
  }
}

}  // namespace tribo
