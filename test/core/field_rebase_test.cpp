// docs/model.md §4 and field.h: the production field's re-basing. At an early refresh whose misfit a few
// beads carry, those beads alone are put on new lines and their rows and columns of the field made anew;
// the field must then be what the direct sum gives, as after an all-pairs sum.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/charging.h"
#include "core/direct_sum.h"
#include "core/field.h"
#include "core/bed.h"

namespace tribo {
namespace {

// Charged beads flying on straight lines through a 20 mm cube, none closer than 2.5 mm: no contacts,
// so every change of a line is the test's own.
Beads flying_beads(int count, unsigned seed) {
  Random rng(seed);
  Beads b;
  while (static_cast<int>(b.size()) < count) {
    const double x = 0.02 * rng.uniform(), y = 0.02 * rng.uniform(), z = 0.02 * rng.uniform();
    bool clear = true;
    for (std::size_t i = 0; i < b.size() && clear; ++i)
      clear = std::hypot(b.x[i] - x, b.y[i] - y, b.z[i] - z) > 2.5e-3;
    if (!clear) continue;
    b.add(x, y, z, 1e-3, 2500);
    b.vx.back() = 0.6 * (rng.uniform() - 0.5);  // m/s
    b.vy.back() = 0.6 * (rng.uniform() - 0.5);
    b.vz.back() = 0.6 * (rng.uniform() - 0.5);
    b.charge.back() = 1e-10 * (rng.uniform() < 0.8 ? rng.uniform() : -rng.uniform());
  }
  return b;
}

constexpr double kStep = 1e-6;  // s

FieldSettings rebasing_settings(int rebase_beads) {
  FieldSettings s;
  s.threads = 1;
  s.refresh_interval = 50;  // steps: the sums at 0 and 1 (a first slope), then on the clock at 51, 101, 151
  s.rebase_beads = rebase_beads;
  return s;
}

// the beads one step on along their lines, and the field updated
void fly(Beads& b, FieldSolver& field, std::uint64_t& step) {
  for (std::size_t i = 0; i < b.size(); ++i) {
    b.x[i] += kStep * b.vx[i];
    b.y[i] += kStep * b.vy[i];
    b.z[i] += kStep * b.vz[i];
  }
  field.update(b, ++step);
}

// A bed on its lines for `before` steps (60: a slope from the sums at 1 and 51); then bead 7 reverses (as
// at an impact) if `bounce`, and gains `charge_gain` of its charge; the beads fly on to step `last` (99:
// before the next sum on the clock, at 101). The field's error against the direct sum at each step from
// before + 1 on, and the early refreshes the bounce called for.
constexpr int kBounced = 7;

struct Flight {
  int first = 0;                   // the first step of error: before + 1
  std::vector<double> error;       // RMS relative, steps first..last
  std::vector<double> own_error;   // bead 7's relative error of E
  int early = -1;                  // the step of the first early refresh (−1: none)
  std::uint64_t sums = 0, rebases = 0;
};

Flight fly_on(int rebase_beads, bool bounce, double charge_gain, std::uint64_t last = 99, int before = 60) {
  Beads b = flying_beads(200, 5);
  FieldSolver field;
  field.configure(rebasing_settings(rebase_beads));
  field.set_time_step(kStep);
  std::uint64_t step = 0;
  field.update(b, step);
  for (int k = 0; k < before; ++k) fly(b, field, step);
  if (bounce) {
    b.vx[kBounced] = -b.vx[kBounced];
    b.vz[kBounced] = -b.vz[kBounced] + 0.3;
  }
  b.charge[kBounced] *= 1 + charge_gain;  // the charge an impact moves
  const std::uint64_t sums_before = field.refreshes(), rebases_before = field.rebases();
  Flight f;
  f.first = before + 1;
  std::vector<double> ex(b.size()), ey(b.size()), ez(b.size());
  while (step < last) {
    fly(b, field, step);
    if (f.early < 0 && (field.refreshes() > sums_before || field.rebases() > rebases_before)) f.early = int(step);
    direct_field(b, ex.data(), ey.data(), ez.data());
    f.error.push_back(
        field_error(field.ex.data(), field.ey.data(), field.ez.data(), ex.data(), ey.data(), ez.data(), b.size())
            .rms_relative);
    const int j = kBounced;
    f.own_error.push_back(std::hypot(field.ex[j] - ex[j], field.ey[j] - ey[j], field.ez[j] - ez[j]) /
                          std::hypot(ex[j], ey[j], ez[j]));
  }
  f.sums = field.refreshes() - sums_before;
  f.rebases = field.rebases() - rebases_before;
  return f;
}

// the worst RMS relative error from `step` on
double worst_from(const Flight& f, int step) {
  double worst = 0;
  for (std::size_t k = std::size_t(step - f.first); k < f.error.size(); ++k) worst = std::max(worst, f.error[k]);
  return worst;
}

TEST(FieldRebaseTest, ABeadReBasedAfterAnImpactLeavesTheFieldAsIfItHadNotBounced) {
  const Flight straight = fly_on(4, false, 0), summed = fly_on(0, true, 0), rebased = fly_on(4, true, 0);
  // the lines alone call for no early refresh; the bounce for one: an all-pairs sum without re-basing,
  // a re-basing with it, at the same step
  EXPECT_EQ(straight.early, -1);
  ASSERT_GT(rebased.early, 61);
  EXPECT_EQ(summed.early, rebased.early);
  EXPECT_EQ(summed.sums, 1u);
  EXPECT_EQ(summed.rebases, 0u);
  EXPECT_EQ(rebased.sums, 0u);
  EXPECT_EQ(rebased.rebases, 1u);
  // at the re-basing the bead's own field is summed anew: exact but for rounding
  const std::size_t at = std::size_t(rebased.early - rebased.first);
  EXPECT_LE(rebased.own_error[at], 1e-9);
  EXPECT_GT(rebased.own_error[at - 1], 1e-4);  // (the bounce had thrown it off by this much)
  // and from then on the field is as good as the lines' extrapolation for the beads that did not bounce:
  // the bounce's error is gone, the rest (the extrapolation's over 50 steps, ~1e-4 here) stays until the
  // sum on the clock, as it would without the bounce
  const double worst = worst_from(rebased, rebased.early), baseline = worst_from(straight, rebased.early);
  EXPECT_LE(worst, 1.05 * baseline);
  EXPECT_LE(worst, 1e-3);
  RecordProperty("rms_error_rebased", std::to_string(worst));
  RecordProperty("rms_error_without_the_bounce", std::to_string(baseline));
  RecordProperty("rms_error_summed", std::to_string(worst_from(summed, rebased.early)));
}

TEST(FieldRebaseTest, TheSumAfterAReBasingTakesTheBeadsNewLine) {
  // bead 7 bounces at step 75 and is re-based (at ~89); then the all-pairs sum on the clock at step 101
  // (the only one) gives the slope that carries the field to the next at 151. Bead 7 is on its new line
  // there, and the misfit check holds it to that line; the slope must follow the line too, not the chord
  // of its term from the sum at step 51 to now (half of it at the old velocity), or the field drifts off
  // unseen. (Most of the error here is the other beads' 50-step extrapolation, as without the bounce.)
  const Flight straight = fly_on(4, false, 0, 149, 75), rebased = fly_on(4, true, 0, 149, 75);
  ASSERT_LT(rebased.early, 101);
  EXPECT_EQ(straight.sums, 1u);
  EXPECT_EQ(rebased.sums, 1u);
  EXPECT_EQ(rebased.rebases, 1u);
  const double worst = worst_from(rebased, 101), baseline = worst_from(straight, 101);
  double own = 0, own_baseline = 0;  // bead 7's own field, whose row the bounce also moved
  for (std::size_t k = std::size_t(101 - rebased.first); k < rebased.own_error.size(); ++k) {
    own = std::max(own, rebased.own_error[k]);
    own_baseline = std::max(own_baseline, straight.own_error[k]);
  }
  EXPECT_LE(worst, 1.05 * baseline);  // (with the chord: 1.09)
  EXPECT_LE(own, 1.2 * own_baseline);  // (with the chord: 2.05)
  RecordProperty("own_error_after_the_sum_rebased", std::to_string(own));
  RecordProperty("own_error_after_the_sum_without_the_bounce", std::to_string(own_baseline));
  RecordProperty("rms_error_after_the_sum_rebased", std::to_string(worst));
  RecordProperty("rms_error_after_the_sum_without_the_bounce", std::to_string(baseline));
}

TEST(FieldRebaseTest, TheChargeAnImpactMovesRidesItsBead) {
  // bead 7 gains half again its charge and flies on: the field of the gain, added at once (it is above the
  // charge tolerance), moves with the bead when re-basing is on; the plain field holds it where it was added
  // until the next sum
  const Flight plain = fly_on(4, false, 0), riding = fly_on(4, false, 0.5), held = fly_on(0, false, 0.5);
  EXPECT_EQ(riding.early, -1);
  EXPECT_EQ(held.early, -1);
  const double worst_plain = worst_from(plain, 61), worst_riding = worst_from(riding, 61),
               worst_held = worst_from(held, 61);
  EXPECT_LE(worst_riding, 1.05 * worst_plain);
  EXPECT_GT(worst_held, 1.3 * worst_plain);
  RecordProperty("rms_error_riding", std::to_string(worst_riding));
  RecordProperty("rms_error_held", std::to_string(worst_held));
  RecordProperty("rms_error_without_the_gain", std::to_string(worst_plain));
}

}  // namespace
}  // namespace tribo
