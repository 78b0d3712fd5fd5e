// snapshot: renders the bed from particles/states to PNG (OSMesa, off-screen), on the service call
// snapshot/render and, when ~every > 0, every ~every seconds of sim time. The plate is drawn where
// shaker/state last put it. A thin shell over render/snapshot.
#include <ros/ros.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <sys/stat.h>

#include <tribo_rig/ParticleStates.h>
#include <tribo_rig/RenderSnapshot.h>
#include <tribo_rig/ShakerState.h>

#include "ros/node_config.h"
#include "render/snapshot.h"
#include "ros/msg_conversion.h"

namespace tribo {
namespace {

const char* const kNode = "snapshot";

class SnapshotNode {
 public:
  SnapshotNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) {
    const RigConfig config = load_node_config(nh, kNode);
    SnapshotOptions o;
    o.width = static_cast<int>(checked_param(pnh, kNode, "width", 1280, 16, 8192, "pixels"));
    o.height = static_cast<int>(checked_param(pnh, kNode, "height", 720, 16, 8192, "pixels"));
    o.charge_scale = checked_param(pnh, kNode, "charge_scale", 0, 0, 1, "C (0: the largest |q| of the frame)");
    o.box_radius = config.box_radius;
    o.wall_height = config.wall_height;
    std::string camera;
    pnh.param<std::string>("camera", camera, "oblique");
    try {
      o.camera = camera_from_name(camera);
    } catch (const std::exception& e) {
      fatal(kNode, "parameter " + pnh.resolveName("camera") + ": " + e.what());
    }
    every_ = checked_param(pnh, kNode, "every", 0, 0, 1e6, "s of sim time (0: only on snapshot/render)");
    pnh.param<std::string>("directory", directory_, ".");
    mkdir(directory_.c_str(), 0755);
    density_ = config.bead_material.density;
    try {
      renderer_ = std::make_unique<SnapshotRenderer>(o);
    } catch (const std::exception& e) {
      fatal(kNode, e.what());
    }
    // a deep queue: a periodic snapshot must not be lost while the one before is being drawn
    states_sub_ = nh.subscribe("particles/states", 1000, &SnapshotNode::on_states, this);
    plate_sub_ = nh.subscribe("shaker/state", 10, &SnapshotNode::on_plate, this);
    render_srv_ = nh.advertiseService("snapshot/render", &SnapshotNode::on_render, this);
  }

 private:
  void on_plate(const tribo_rig::ShakerState& msg) { plate_ = msg.displacement; }

  void on_states(const tribo_rig::ParticleStates::ConstPtr& msg) {
    latest_ = msg;
    const double t = msg->header.stamp.toSec();
    if (every_ > 0 && t + 1e-9 >= next_) {
      std::string message;
      render(default_path(t), message);
      next_ = (std::floor(t / every_ + 1e-9) + 1) * every_;
    }
  }

  std::string default_path(double t) const {
    char name[64];
    std::snprintf(name, sizeof name, "/snapshot_%010.4f.png", t);
    return directory_ + name;
  }

  bool render(const std::string& path, std::string& message) {
    if (!latest_) {
      message = "no particles/states received yet";
      return false;
    }
    from_msg(*latest_, beads_, density_);
    double mass = 0;
    for (double m : beads_.mass) mass += m;
    try {
      renderer_->render(beads_, {latest_->header.stamp.toSec(), plate_, mass});
      renderer_->write_png(path);
    } catch (const std::exception& e) {
      message = e.what();
      ROS_ERROR("%s: %s", kNode, message.c_str());
      return false;
    }
    message = "t = " + std::to_string(latest_->header.stamp.toSec()) + " s, " + std::to_string(beads_.size()) +
              " beads: " + path;
    ROS_INFO("%s: %s", kNode, message.c_str());
    return true;
  }

  bool on_render(tribo_rig::RenderSnapshot::Request& req, tribo_rig::RenderSnapshot::Response& res) {
    res.path = req.path.empty() ? default_path(latest_ ? latest_->header.stamp.toSec() : 0.0) : req.path;
    res.success = render(res.path, res.message);
    return true;
  }

  std::unique_ptr<SnapshotRenderer> renderer_;
  tribo_rig::ParticleStates::ConstPtr latest_;
  Beads beads_;
  double density_ = 2500, plate_ = 0, every_ = 0, next_ = 0;
  std::string directory_;
  ros::Subscriber states_sub_, plate_sub_;
  ros::ServiceServer render_srv_;
};

}  // namespace
}  // namespace tribo

int main(int argc, char** argv) {
  ros::init(argc, argv, "snapshot");
  ros::NodeHandle nh, pnh("~");
  tribo::SnapshotNode node(nh, pnh);
  ros::spin();
  return 0;
}
