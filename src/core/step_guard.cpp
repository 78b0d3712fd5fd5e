#include "core/step_guard.h"

#include "core/checkpoint_file.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace tribo {
namespace {

const char* kWallNames[kWallCount] = {"the plate", "the side wall", "the lid"};

StepFault fault_at(const DemSystem& s, int i, const char* what, const std::string& detail) {
  const Beads& b = s.beads();
  StepFault f;
  f.what = what;
  f.bead = i;
  f.x = b.x[i], f.y = b.y[i], f.z = b.z[i];
  f.vx = b.vx[i], f.vy = b.vy[i], f.vz = b.vz[i];
  f.charge = b.charge[i];
  f.step = s.step_count();
  f.time = s.time();
  f.detail = detail;
  // the bead's contacts at the last step: pair slots with an area, and walls
  std::ostringstream c;
  c.precision(4);
  const NeighbourList& list = s.neighbours();
  for (std::size_t k = 0; k < list.pair_count(); ++k) {
    const int a = list.owner[k], other = list.neighbour[k];
    if ((a != i && other != i) || list.slots.contact_area[k] == 0) continue;
    c << (c.tellp() > 0 ? ", " : "") << "bead " << (a == i ? other : a) << " (S = " << list.slots.contact_area[k]
      << " m²)";
  }
  for (int w = 0; w < kWallCount; ++w)
    if (static_cast<std::size_t>(i) < s.wall_slots().contact_area[w].size() && s.wall_slots().contact_area[w][i] != 0)
      c << (c.tellp() > 0 ? ", " : "") << kWallNames[w] << " (S = " << s.wall_slots().contact_area[w][i] << " m²)";
  f.contacts = c.tellp() > 0 ? c.str() : "none";
  return f;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

std::string StepFault::message() const {
  std::ostringstream m;
  m << what << ": bead " << bead << " at step " << step << " (t = " << number(time) << " s): " << detail
    << "; position (" << number(x) << ", " << number(y) << ", " << number(z) << ") m, velocity (" << number(vx)
    << ", " << number(vy) << ", " << number(vz) << ") m/s, charge " << number(charge) << " C; contacts at the last step: "
    << contacts;
  return m.str();
}

namespace {

std::optional<StepFault> deep_overlap(const DemSystem& s, const StepLimits& limits) {
  const DeepestContact& deepest = s.deepest_contact();
  if (deepest.overlap_fraction > limits.max_overlap_fraction) {
    const std::string with =
        deepest.other_bead >= 0 ? "bead " + std::to_string(deepest.other_bead) : std::string(kWallNames[deepest.wall]);
    return fault_at(s, deepest.bead, "overlap too deep",
                    "overlap with " + with + " is " + number(100 * deepest.overlap_fraction) + "% of the diameter (at most " +
                        number(100 * limits.max_overlap_fraction) + "%)");
  }
  return std::nullopt;
}

}  // namespace

std::optional<StepFault> check_state(const DemSystem& s, const StepLimits& limits) {
  const Box& box = s.box();
  const std::vector<double>& radius = s.radii();  // (not the beads: the block stepper's view stays as it is)
  const double plate = s.plate().displacement;
  const double margin = limits.escape_margin > 0 ? limits.escape_margin : 2 * (radius.empty() ? 0.0 : radius[0]);
  const double reach = box.radius + margin;
  const double floor = plate - margin;
  const double top = box.lid_enabled ? plate + box.lid_height + margin : limits.ceiling;
  const DriftSurvey* survey = s.drift_survey();
  if (survey) {  // the drift's survey found nothing: done without reading a bead
    const double outside =
        std::max(survey->r2_max - reach * reach, std::max(floor - survey->z_min, survey->z_max - top));
    if (std::isfinite(survey->finite_sum) && outside <= 0) return deep_overlap(s, limits);
  }
  const Beads& b = s.beads();
  const std::size_t n = b.size();
  const double* __restrict x = b.x.data();
  const double* __restrict y = b.y.data();
  const double* __restrict z = b.z.data();
  const double* __restrict vx = b.vx.data();
  const double* __restrict vy = b.vy.data();
  const double* __restrict vz = b.vz.data();
  const double* __restrict q = b.charge.data();
  // the drift of the last step surveyed the beads as it moved them: when that survey finds nothing, the
  // positions and velocities are sound and the beads inside, at no cost of its own; else (or with no
  // survey of this state) one pass over the beads, branch-free
  double sum = 0, outside = -1;
  if (survey) {
    sum = survey->finite_sum;
    outside = std::max(survey->r2_max - reach * reach, std::max(floor - survey->z_min, survey->z_max - top));
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      sum += (x[i] + y[i] + z[i]) + (vx[i] + vy[i] + vz[i]);
      const double radial = x[i] * x[i] + y[i] * y[i] - reach * reach;
      outside = std::max(outside, std::max(radial, std::max(floor - z[i], z[i] - top)));
    }
  }
  // a charge goes NaN at a contact; its force q E is NaN at once, and its velocity, which the next drift
  // sees. Charges themselves are scanned where something else was found.
  if (!std::isfinite(sum) || !(outside <= 0)) {
    for (std::size_t i = 0; i < n; ++i) sum += q[i];
  }
  if (!std::isfinite(sum)) {
    // positions first, then charges, then velocities, each over all beads: a NaN force reaches every
    // velocity through the field within a step, while the bead it began with is the one whose position
    // (or charge) went first
    const double* quantity[7] = {x, y, z, q, vx, vy, vz};
    const char* names[7] = {"x", "y", "z", "charge", "vx", "vy", "vz"};
    for (int k = 0; k < 7; ++k)
      for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(quantity[k][i]))
          return fault_at(s, static_cast<int>(i), "non-finite state",
                          std::string(names[k]) + " is " + number(quantity[k][i]));
    // finite values whose sum overflowed: not a fault of the state
  }
  if (outside > 0) {
    for (std::size_t i = 0; i < n; ++i) {
      const double r = std::sqrt(x[i] * x[i] + y[i] * y[i]);
      if (r > reach)
        return fault_at(s, static_cast<int>(i), "left the box",
                        "radial position " + number(r) + " m beyond the side wall at " + number(box.radius) + " m");
      if (z[i] < floor)
        return fault_at(s, static_cast<int>(i), "left the box",
                        "height " + number(z[i]) + " m below the plate at " + number(plate) + " m");
      if (z[i] > top)
        return fault_at(s, static_cast<int>(i), "left the box",
                        "height " + number(z[i]) + " m above the " + (box.lid_enabled ? "lid" : "ceiling") + " at " +
                            number(top - (box.lid_enabled ? margin : 0)) + " m");
    }
  }
  return deep_overlap(s, limits);
}

std::optional<StepFault> GuardedStepper::step() {
  system_.step();
  std::optional<StepFault> fault = check_state(system_, limits_);
  if (fault) {
    fault_step_ = system_.step_count();
  } else if (system_.step_count() - last_good_step_ >= copy_every_) {
    last_good_ = system_;  // reuses the copy's arrays: no allocation once the bed has its size
    last_good_step_ = system_.step_count();
  }
  return fault;
}

void GuardedStepper::write_state_before_fault(const std::string& path) {
  if (fault_step_ == 0) throw std::runtime_error("no fault to write the state before");
  last_good_.run(fault_step_ - 1 - last_good_step_);
  last_good_step_ = fault_step_ - 1;
  write_checkpoint(last_good_, path);
}

}  // namespace tribo
