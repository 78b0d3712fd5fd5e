#include "core/cell_grid.h"

#include <algorithm>
#include <cmath>

namespace tribo {

void CellGrid::reserve(std::size_t cells, std::size_t beads) {
  start_.reserve(cells + 1);
  fill_.reserve(cells + 1);
  cell_of_.reserve(beads);
  sorted_.reserve(beads);
}

void CellGrid::bin(const double* x, const double* y, const double* z, std::size_t n, const double origin[3],
                   double cell_size, const int dims[3]) {
  for (int d = 0; d < 3; ++d) dims_[d] = std::max(1, dims[d]);
  const int count = cells();
  auto index = [&](double v, int axis) {  // clamped before the cast: a far or non-finite value is a border cell
    const double c = std::floor((v - origin[axis]) / cell_size);
    return !(c >= 0) ? 0 : c >= dims_[axis] - 1 ? dims_[axis] - 1 : static_cast<int>(c);
  };
  start_.assign(count + 1, 0);
  cell_of_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    cell_of_[i] = cell(index(x[i], 0), index(y[i], 1), index(z[i], 2));
    ++start_[cell_of_[i] + 1];
  }
  for (int c = 0; c < count; ++c) start_[c + 1] += start_[c];
  fill_.assign(start_.begin(), start_.end() - 1);
  sorted_.resize(n);
  for (std::size_t i = 0; i < n; ++i) sorted_[fill_[cell_of_[i]]++] = static_cast<int>(i);
}

}  // namespace tribo
