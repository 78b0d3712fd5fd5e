// Off-screen snapshots of the bed (docs/rig.md): beads as lit, shaded spheres coloured by charge on a
// diverging map centred on zero, the cylinder's outline and the plate, a colour bar in nC, and the sim
// time and bed mass written on the image. OSMesa (software GL): no display, no GPU. No ROS here.
#pragma once

#include <Eigen/Dense>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/beads.h"

namespace tribo {

using Rgb = std::array<double, 3>;  // 0..1

// The diverging colour map: blue (−1) through near-white (0) to red (+1); t is clamped to [−1, 1].
Rgb charge_colour(double t);

enum class Camera { kSide, kOblique, kTop };
// "side" | "oblique" | "top"; throws std::invalid_argument naming the allowed values
Camera camera_from_name(const std::string& name);

struct SnapshotOptions {
  int width = 1280, height = 720;  // pixels
  Camera camera = Camera::kOblique;
  double charge_scale = 0;         // C at the ends of the colour map; 0: the largest |q| in the frame
  double box_radius = 0.025;       // m
  double wall_height = 0.05;       // m
  std::string font = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
};

// What the frame shows besides the beads.
struct SnapshotScene {
  double time = 0;               // s, sim time
  double plate_displacement = 0; // m, the box is drawn where the plate is
  double bed_mass = 0;           // kg (0: not written)
};

class SnapshotRenderer {
 public:
  explicit SnapshotRenderer(const SnapshotOptions& options);  // throws std::runtime_error
  ~SnapshotRenderer();
  SnapshotRenderer(const SnapshotRenderer&) = delete;
  SnapshotRenderer& operator=(const SnapshotRenderer&) = delete;

  // Renders into the image (RGBA, rows top to bottom).
  void render(const Beads& beads, const SnapshotScene& scene);
  const std::vector<std::uint8_t>& rgba() const { return image_; }
  int width() const { return options_.width; }
  int height() const { return options_.height; }
  Rgb pixel(int x, int y) const;  // 0..1, (0, 0) the top-left corner
  // Where a point (m, rig frame) lands in the image (pixels from the top-left); false if behind the eye.
  bool project(double x, double y, double z, double& px, double& py) const;
  double charge_scale_used() const { return scale_used_; }  // C
  Rgb background() const { return {1.0, 1.0, 1.0}; }
  // Writes the image as PNG; throws std::runtime_error with the path on failure.
  void write_png(const std::string& path) const;

 private:
  void setup_camera(const SnapshotScene& scene);
  void draw_box(const SnapshotScene& scene);
  void draw_beads(const Beads& beads);
  void draw_overlay(const SnapshotScene& scene, std::size_t beads);
  void text(const std::string& s, int x, int baseline, int size, const Rgb& colour);

  SnapshotOptions options_;
  struct Gl;
  std::unique_ptr<Gl> gl_;
  std::vector<std::uint8_t> framebuffer_;  // GL's, bottom row first
  std::vector<std::uint8_t> image_;        // top row first
  Eigen::Matrix4d modelview_ = Eigen::Matrix4d::Identity(), projection_ = Eigen::Matrix4d::Identity();
  double scale_used_ = 0;
};

}  // namespace tribo
