// docs/model.md §6: collision bookkeeping over a moving window. A collision is one contiguous overlap episode.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/collision_window.h"
#include "core/dem.h"
#include "rig_fixture.h"

namespace tribo {
namespace {

using testing::quiet_rig;

struct Episode {
  double start;          // s
  double impact_speed;   // m/s, approach speed at the first step in contact
};

TEST(CollisionWindowTest, CountsSpeedsAndChargeOfTheEpisodesThatBeganInTheWindow) {
  // a charging bead bouncing on the static plate, watched from outside: each run of steps with a
  // contact area is one episode
  RigConfig c = quiet_rig();
  c.charging.enabled = true;
  c.charging.relaxation_fraction = 0;  // only transfer: the bead's charge change is ΔQ^t
  DemSystem s(c);
  const double r = c.bead_radius();
  s.add_bead(0, 0, r + 0.01, r);  // dropped from 10 mm
  const double window = 0.1, interval = 0.005;
  CollisionWindow w(window, interval);
  const auto chunk = static_cast<std::uint64_t>(std::llround(interval / c.time_step));
  std::vector<Episode> episodes;
  std::vector<double> sample_times, sample_charges;
  w.sample(s.time(), s.collisions());
  sample_times.push_back(s.time());
  sample_charges.push_back(s.beads().charge[0]);
  bool in = false;
  for (int k = 0; k < 60; ++k) {  // 0.3 s: many bounces, then rest
    for (std::uint64_t step = 0; step < chunk; ++step) {
      const double vz = s.beads().vz[0];
      s.step();
      const bool now = s.wall_slots().contact_area[kPlate][0] > 0;
      if (now && !in) episodes.push_back({s.time(), -vz});
      in = now;
    }
    w.sample(s.time(), s.collisions());
    sample_times.push_back(s.time());
    sample_charges.push_back(s.beads().charge[0]);
    if (k == 12 || k == 30) {  // after 65 ms (window not yet full) and 155 ms (full)
      const WindowStats stats = w.stats();
      const double t_end = s.time();
      const double t_start = sample_times[sample_times.size() - 1 - std::min<std::size_t>(sample_times.size() - 1, 20)];
      EXPECT_NEAR(stats.window, t_end - t_start, 1e-12);
      std::uint64_t count = 0;
      double speed = 0;
      for (const Episode& e : episodes)
        if (e.start > t_start + 1e-12 && e.start <= t_end + 1e-12) {
          ++count;
          speed += e.impact_speed;
        }
      const ContactTypeWindow& plate = stats.type[kBeadPlate];
      EXPECT_EQ(plate.count, count) << "at t = " << t_end;
      EXPECT_GT(count, 0u);
      EXPECT_NEAR(plate.rate, count / stats.window, 1e-9);
      // (watched from outside, the speed is read half a step earlier than the counter reads it)
      if (count) {
        EXPECT_NEAR(plate.mean_impact_speed, speed / count, 1e-2 * speed / count);
      }
      const double dq = sample_charges.back() - sample_charges[sample_charges.size() - 1 -
                                                                std::min<std::size_t>(sample_charges.size() - 1, 20)];
      EXPECT_NEAR(plate.mean_transferred * plate.count, dq, 1e-9 * std::abs(dq));
      EXPECT_EQ(stats.type[kBeadBead].count, 0u);
      EXPECT_EQ(stats.type[kBeadSideWall].count, 0u);
    }
  }
  // the bed came to rest: the last window holds the last bounces only, or none
  EXPECT_LT(w.stats().type[kBeadPlate].count, episodes.size());
}

}  // namespace
}  // namespace tribo
