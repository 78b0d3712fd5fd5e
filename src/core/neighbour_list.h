// Neighbour search: a cell grid (cell_grid.h) builds a half Verlet list (j > i) with a skin; the list is rebuilt
// when a bead has moved more than half the skin. Per-pair contact state (the tangential spring, the
// last contact area) lives in slots parallel to the list and is carried across rebuilds.
#pragma once

#include <cstdint>
#include <vector>

#include "core/beads.h"
#include "core/cell_grid.h"

namespace tribo {

// The per-pair state a contact keeps between steps (one entry per list slot).
struct PairSlots {
  std::vector<double> xi_x, xi_y, xi_z;  // tangential spring history, m
  std::vector<double> contact_area;      // S at the last step, m² (0: not in contact)

  void resize(std::size_t n);
  std::size_t size() const { return xi_x.size(); }
  // Copies slot `from` of `other` into slot `to` of this.
  void copy_slot(const PairSlots& other, std::size_t from, std::size_t to);
  void clear_slot(std::size_t to);
};

class NeighbourList {
 public:
  // cutoff: contact distance R_i + R_j is at most 2 max_radius; pairs closer than 2 max_radius + skin
  // are listed. box_radius bounds x and y (beads may overlap the wall slightly).
  void configure(double max_radius, double skin, double box_radius);

  // Rebuilds if any bead moved more than skin/2 − margin since the last build; returns whether it did.
  // margin (m): how far a bead may still move before the list is looked at again (the block stepper's
  // flights; 0 for a list looked at every step).
  bool update(const Beads& beads, double margin = 0);
  double skin() const { return skin_; }
  void rebuild(const Beads& beads);

  std::size_t pair_count() const { return neighbour.size(); }
  std::uint64_t builds() const { return builds_; }

  std::vector<int> first;      // CSR: the neighbours of i are neighbour[first[i] .. first[i+1])
  std::vector<int> neighbour;  // j > i, ascending per i
  std::vector<int> owner;      // i of each slot, so the pair loop can run flat over slots
  PairSlots slots;
  // positions at the last build (a checkpoint keeps them: the same build gives the same list)
  const std::vector<double>& built_x() const { return x0_; }
  const std::vector<double>& built_y() const { return y0_; }
  const std::vector<double>& built_z() const { return z0_; }

 private:
  double cutoff_ = 0, skin_ = 0, box_radius_ = 0;
  std::uint64_t builds_ = 0;
  std::vector<double> x0_, y0_, z0_;  // positions at the last build
  CellGrid grid_;  // reused between builds: grows, never shrinks
  // the previous list, to carry the slots over
  std::vector<int> old_first_, old_neighbour_;
  PairSlots old_slots_;
};

}  // namespace tribo
