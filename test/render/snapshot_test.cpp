// The snapshot renderer (issue 5): colours where the beads are, background where they are not.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <utility>
#include <vector>

#include "render/snapshot.h"

namespace tribo {
namespace {

// Hue preserved: the pixel is the map's colour times a brightness factor in (0, 1].
void expect_shaded(const Rgb& pixel, const Rgb& colour, const std::string& what) {
  double k = 0;
  for (int c = 0; c < 3; ++c) k = std::max(k, pixel[c] / colour[c]);
  ASSERT_GT(k, 0.2) << what << ": too dark to tell";
  EXPECT_LE(k, 1.0 + 2.0 / 255) << what;
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(pixel[c], k * colour[c], 3.0 / 255 + 0.02 * k * colour[c])
        << what << ", channel " << c << ": pixel (" << pixel[0] << ", " << pixel[1] << ", " << pixel[2]
        << ") is not a shade of (" << colour[0] << ", " << colour[1] << ", " << colour[2] << ")";
}

TEST(SnapshotTest, BeadsShowTheirChargesColourAtTheirCentresAndTheBackgroundElsewhere) {
  for (Camera camera : {Camera::kSide, Camera::kOblique, Camera::kTop}) {
    SnapshotOptions o;
    o.width = 640;
    o.height = 360;
    o.camera = camera;
    o.charge_scale = 1e-10;  // C
    SnapshotRenderer r(o);
    Beads b;
    const double q = 1e-10;
    b.add(-0.012, 0.0, 0.008, 1e-3, 2500);
    b.add(0.0, 0.0, 0.008, 1e-3, 2500);
    b.add(0.012, 0.0, 0.008, 1e-3, 2500);
    b.charge = {-q, 0.0, q};
    r.render(b, {1.25, 0, 1e-3});
    for (int i = 0; i < 3; ++i) {
      double px, py;
      ASSERT_TRUE(r.project(b.x[i], b.y[i], b.z[i], px, py));
      expect_shaded(r.pixel(int(px), int(py)), charge_colour(b.charge[i] / q),
                    "bead " + std::to_string(i) + " (camera " + std::to_string(int(camera)) + ")");
    }
    // the background where there is nothing: the bottom corners, and (not from the top, where the plate
    // lies behind) just above the middle bead by 2.5 radii, between the beads and the far rim
    std::vector<std::pair<int, int>> empty{{2, r.height() - 3}, {r.width() / 2, r.height() - 3}};
    double px, py;
    ASSERT_TRUE(r.project(0.0, 0.0, 0.008 + 2.5e-3, px, py));
    if (camera == Camera::kSide) empty.push_back({int(px), int(py)});
    for (auto [x, y] : empty) {
      const Rgb bg = r.pixel(x, y);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(bg[c], r.background()[c], 1e-9) << "camera " << int(camera) << " at " << x << ", " << y;
    }
  }
}

TEST(SnapshotTest, EmptyBedRendersTheBoxAlone) {
  SnapshotOptions o;
  o.width = 480;
  o.height = 320;
  SnapshotRenderer r(o);
  r.render(Beads(), {0, 0, 0});
  int box = 0, coloured = 0;
  for (int y = 0; y < r.height(); ++y)
    for (int x = 0; x < r.width() * 3 / 4; ++x) {  // left of the colour bar
      const Rgb p = r.pixel(x, y);
      const double hi = std::max({p[0], p[1], p[2]}), lo = std::min({p[0], p[1], p[2]});
      if (hi < 0.9) ++box;                   // plate or outline (or text: small)
      if (hi - lo > 0.3 && p[0] > p[2]) ++coloured;  // a positively charged bead's red
    }
  EXPECT_GT(box, 1000) << "the plate and the cylinder should be drawn";
  EXPECT_EQ(coloured, 0);
  // the plate's centre is the plate's grey
  double px, py;
  ASSERT_TRUE(r.project(0, 0, 0, px, py));
  const Rgb plate = r.pixel(int(px), int(py));
  EXPECT_LT(plate[0], 0.8);
  EXPECT_NEAR(plate[0], plate[1], 0.05);
}

TEST(SnapshotTest, WritesAPngAndRefusesAnUnknownCamera) {
  SnapshotOptions o;
  o.width = 64;
  o.height = 48;
  SnapshotRenderer r(o);
  r.render(Beads(), {});
  const std::string path = ::testing::TempDir() + "tribo_snapshot_test_" + std::to_string(getpid()) + ".png";
  r.write_png(path);
  std::ifstream f(path, std::ios::binary);
  char magic[8] = {};
  f.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  std::remove(path.c_str());
  EXPECT_THROW(camera_from_name("fisheye"), std::invalid_argument);
  EXPECT_THROW(r.write_png("/nonexistent_dir/x.png"), std::runtime_error);
}

}  // namespace
}  // namespace tribo
