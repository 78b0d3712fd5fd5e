// A cell grid over points: the one binning the neighbour search (neighbour_list.h) and the near field
// (near_field.h) share. Cells are cubes of one side over dims[0] × dims[1] × dims[2] cells from an origin,
// x fastest; a counting sort puts each cell's beads together, in ascending bead index, so that a cell (and
// a row of cells along x) is one contiguous range. Indices are clamped: a bead outside the grid lands in
// a border cell and stays correct, only slower.
#pragma once

#include <cstddef>
#include <vector>

namespace tribo {

class CellGrid {
 public:
  // Room for this many cells and beads, taken now: later bins within it allocate nothing.
  void reserve(std::size_t cells, std::size_t beads);
  std::size_t cell_capacity() const { return start_.capacity(); }

  // Bins n points (m) into cells of side `cell_size` (m) from `origin` (m).
  void bin(const double* x, const double* y, const double* z, std::size_t n, const double origin[3],
           double cell_size, const int dims[3]);

  int dim(int axis) const { return dims_[axis]; }
  int cells() const { return dims_[0] * dims_[1] * dims_[2]; }
  int cell(int cx, int cy, int cz) const { return cx + dims_[0] * (cy + dims_[1] * cz); }
  void coordinates(int cell, int& cx, int& cy, int& cz) const {
    cx = cell % dims_[0];
    cy = (cell / dims_[0]) % dims_[1];
    cz = cell / (dims_[0] * dims_[1]);
  }
  int cell_of(std::size_t bead) const { return cell_of_[bead]; }
  // the sorted beads of cells first..last (inclusive), a contiguous range of sorted positions
  int begin(int cell) const { return start_[cell]; }
  int end(int cell) const { return start_[cell + 1]; }
  int bead_at(std::size_t sorted_position) const { return sorted_[sorted_position]; }
  const int* start_data() const { return start_.data(); }
  const int* sorted_data() const { return sorted_.data(); }

 private:
  int dims_[3] = {1, 1, 1};
  std::vector<int> start_;    // cells + 1: the first sorted position of each cell
  std::vector<int> fill_;     // scratch of the sort
  std::vector<int> cell_of_;  // the cell of each bead
  std::vector<int> sorted_;   // bead indices, by cell
};

}  // namespace tribo
