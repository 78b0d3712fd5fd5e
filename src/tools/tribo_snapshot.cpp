// tribo_snapshot: renders the bed from a bag's particles/states (OSMesa, no display) to PNG: at one sim
// time, or a series every n seconds (numbered PNGs). The plate is drawn where shaker/state puts it, if
// the bag has it. --bench N renders the frame at --time N times and reports frames per second.
//
//   tribo_snapshot --bag run.bag [--time T | --every DT] [--out FILE.png | DIR] [--width W] [--height H]
//                  [--camera side|oblique|top] [--charge-scale C] [--bench N]
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <sys/stat.h>

#include <tribo_rig/BedCharge.h>
#include <tribo_rig/ParticleStates.h>
#include <tribo_rig/ShakerState.h>

#include "render/snapshot.h"
#include "ros/msg_conversion.h"

namespace {

int usage(const char* why) {
  std::fprintf(stderr,
               "tribo_snapshot: %s\n"
               "usage: tribo_snapshot --bag FILE [--time T | --every DT] [--out FILE.png | DIR] [--width W]\n"
               "       [--height H] [--camera side|oblique|top] [--charge-scale C] [--bench N]\n"
               "  --time T          s of sim time (default: the last particles/states in the bag)\n"
               "  --every DT        a series every DT s of sim time, DIR/snapshot_0000.png, ...\n"
               "  --charge-scale C  C at the ends of the colour map (default: the largest |q| of each frame)\n",
               why);
  return 2;
}

bool parse_number(const char* text, double& out) {
  char* end = nullptr;
  out = std::strtod(text, &end);
  return end && *end == '\0' && std::isfinite(out);
}

}  // namespace

int main(int argc, char** argv) {
  std::string bag_path, out, camera = "oblique";
  double time = NAN, every = 0, width = 1280, height = 720, charge_scale = 0, bench = 0;
  for (int a = 1; a < argc; a += 2) {
    const std::string arg = argv[a];
    if (a + 1 >= argc) return usage(("option " + arg + " needs a value").c_str());
    const char* v = argv[a + 1];
    double* number = nullptr;
    if (arg == "--bag") bag_path = v;
    else if (arg == "--out") out = v;
    else if (arg == "--camera") camera = v;
    else if (arg == "--time") number = &time;
    else if (arg == "--every") number = &every;
    else if (arg == "--width") number = &width;
    else if (arg == "--height") number = &height;
    else if (arg == "--charge-scale") number = &charge_scale;
    else if (arg == "--bench") number = &bench;
    else return usage(("unknown option " + arg).c_str());
    if (number && !parse_number(v, *number)) return usage((arg + " = " + v + " is not a number").c_str());
  }
  if (bag_path.empty()) return usage("--bag is required");
  if (every < 0 || charge_scale < 0 || bench < 0) return usage("--every, --charge-scale and --bench must be >= 0");

  tribo::SnapshotOptions options;
  try {
    options.camera = tribo::camera_from_name(camera);
  } catch (const std::exception& e) {
    return usage(e.what());
  }
  options.width = static_cast<int>(width);
  options.height = static_cast<int>(height);
  options.charge_scale = charge_scale;

  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tribo_snapshot: cannot read the bag %s: %s\n", bag_path.c_str(), e.what());
    return 1;
  }
  // the frames: every particles/states by sim time; the plate's displacement from shaker/state
  std::map<double, tribo_rig::ParticleStates::ConstPtr> frames;
  std::map<double, double> plate;
  double bed_mass = 0;  // kg, m_b from bed/charge; a bag without it: the beads' own mass
  std::size_t read = 0;
  try {
    for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(std::vector<std::string>{"particles/states", "shaker/state", "bed/charge"}))) {
      if (auto s = m.instantiate<tribo_rig::ParticleStates>()) {
        if (s->radius.size() != s->position.size())  // a damaged message: drawn from what came before
          throw std::runtime_error("a particles/states message has " + std::to_string(s->position.size()) +
                                   " positions and " + std::to_string(s->radius.size()) + " radii");
        frames[s->header.stamp.toSec()] = s;
      } else if (auto p = m.instantiate<tribo_rig::ShakerState>()) {
        plate[p->header.stamp.toSec()] = p->displacement;
      } else if (auto c = m.instantiate<tribo_rig::BedCharge>()) {
        bed_mass = c->bed_mass;
      }
      ++read;
    }
  } catch (const std::exception& e) {  // a damaged chunk or message (test/fuzz/fuzz_bags.py --command)
    std::fprintf(stderr, "tribo_snapshot: %s is damaged after %zu messages of the rig topics (%s); drawing from "
                 "those\n", bag_path.c_str(), read, e.what());
  }
  if (frames.empty()) {
    std::fprintf(stderr, "tribo_snapshot: %s has no particles/states (tribo_rig/ParticleStates) to draw; a bag of the "
                 "real rig's instruments has none\n", bag_path.c_str());
    return 1;
  }
  const double first = frames.begin()->first, last = frames.rbegin()->first;
  const double tolerance = 1e-9;
  if (!std::isnan(time) && (time < first - tolerance || time > last + tolerance)) {
    std::fprintf(stderr, "tribo_snapshot: --time %.6g s is outside the bag's particles/states, %.6g to %.6g s\n", time,
                 first, last);
    return 1;
  }

  // the frame shown at t: the last particles/states at or before it
  auto frame_at = [&](double t) { return std::prev(frames.upper_bound(t + tolerance)); };
  auto plate_at = [&](double t) {
    if (plate.empty()) return 0.0;
    auto it = plate.upper_bound(t + tolerance);
    return it == plate.begin() ? it->second : std::prev(it)->second;
  };
  std::vector<double> times;
  if (every > 0) {
    for (double t = std::isnan(time) ? first : time; t <= last + tolerance; t += every) times.push_back(t);
  } else {
    times.push_back(std::isnan(time) ? last : time);
  }
  if (every > 0) {
    if (out.empty()) out = ".";
    mkdir(out.c_str(), 0755);  // a series goes into a directory
  } else if (out.empty()) {
    out = "snapshot.png";
  }

  try {
    tribo::SnapshotRenderer renderer(options);
    tribo::Beads beads;
    for (std::size_t k = 0; k < times.size(); ++k) {
      const auto it = frame_at(times[k]);
      const tribo_rig::ParticleStates& msg = *it->second;
      tribo::from_msg(msg, beads, 2500);
      double mass = bed_mass;
      if (mass <= 0)
        for (std::size_t i = 0; i < beads.size(); ++i) mass += beads.mass[i];
      const tribo::SnapshotScene scene{it->first, plate_at(it->first), mass};
      if (bench > 0) {
        const auto start = std::chrono::steady_clock::now();
        for (int f = 0; f < int(bench); ++f) renderer.render(beads, scene);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("{\"name\": \"snapshot_%zu\", \"beads\": %zu, \"width\": %d, \"height\": %d, \"frames\": %d, "
                    "\"frames_per_second\": %.3f}\n",
                    beads.size(), beads.size(), options.width, options.height, int(bench), bench / wall);
      } else {
        renderer.render(beads, scene);
      }
      std::string path = out;
      if (every > 0) {
        char name[64];
        std::snprintf(name, sizeof name, "/snapshot_%04zu.png", k);
        path += name;
      }
      renderer.write_png(path);
      std::fprintf(stderr, "[tribo_snapshot] t = %.3f s (%zu beads, colour scale +-%.3g nC): %s\n", it->first,
                   beads.size(), renderer.charge_scale_used() * 1e9, path.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tribo_snapshot: %s\n", e.what());
    return 1;
  }
  return 0;
}
