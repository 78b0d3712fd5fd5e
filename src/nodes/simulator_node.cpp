// simulator: the bed itself (docs/rig.md). Owns sim time: builds and settles the bed, vibrates it as
// shaker/drive says, and publishes /clock, particles/states, particles/cloud, bed/charge,
// collisions/stats, rig/markers and the rig → plate transform. A thin shell over the core and the
// same RigOutputs the headless runner writes to bags.
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <sstream>
#include <thread>
#include <utility>

#include <tribo_rig/SaveCheckpoint.h>
#include <tribo_rig/ShakerDrive.h>
#include <tribo_rig/ShakerState.h>

#include "core/bed.h"
#include "core/checkpoint_file.h"
#include "core/step_guard.h"
#include "ros/node_config.h"
#include "ros/msg_conversion.h"
#include "ros/rig_outputs.h"

namespace tribo {
namespace {

const char* const kNode = "simulator";
const char* const kPlateFrame = "plate";

// rig/markers: the plate (a thin disc) and the side wall (a translucent cylinder), in the plate frame
visualization_msgs::MarkerArray box_markers(const RigConfig& c, double t) {
  visualization_msgs::MarkerArray array;
  auto base = [&](int id, int type) {
    visualization_msgs::Marker m;
    m.header.stamp = to_ros_time(t);
    m.header.frame_id = kPlateFrame;
    m.ns = "box";
    m.id = id;
    m.type = type;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1;
    return m;
  };
  visualization_msgs::Marker plate = base(0, visualization_msgs::Marker::CYLINDER);
  plate.scale.x = plate.scale.y = 2 * c.box_radius;
  plate.scale.z = 1e-3;  // m, drawn thickness
  plate.pose.position.z = -0.5e-3;
  plate.color.r = 0.55f; plate.color.g = 0.55f; plate.color.b = 0.6f; plate.color.a = 1.0f;
  array.markers.push_back(plate);
  visualization_msgs::Marker wall = base(1, visualization_msgs::Marker::CYLINDER);
  wall.scale.x = wall.scale.y = 2 * c.box_radius;
  wall.scale.z = c.wall_height;
  wall.pose.position.z = 0.5 * c.wall_height;
  wall.color.r = 0.7f; wall.color.g = 0.8f; wall.color.b = 0.95f; wall.color.a = 0.15f;
  array.markers.push_back(wall);
  int id = 2;
  for (double height : {0.0, c.wall_height}) {  // the cylinder's outline: bottom and top rims
    visualization_msgs::Marker rim = base(id++, visualization_msgs::Marker::LINE_STRIP);
    rim.scale.x = 4e-4;  // m, line width
    rim.color.r = 0.3f; rim.color.g = 0.4f; rim.color.b = 0.6f; rim.color.a = 1.0f;
    for (int k = 0; k <= 64; ++k) {
      geometry_msgs::Point p;
      p.x = c.box_radius * std::cos(2 * M_PI * k / 64);
      p.y = c.box_radius * std::sin(2 * M_PI * k / 64);
      p.z = height;
      rim.points.push_back(p);
    }
    array.markers.push_back(rim);
  }
  return array;
}

class PublisherSink : public OutputSink {
 public:
  explicit PublisherSink(ros::NodeHandle& nh)
      : states_(nh.advertise<tribo_rig::ParticleStates>(kParticleStatesTopic, 10)),
        charge_(nh.advertise<tribo_rig::BedCharge>(kBedChargeTopic, 100)),
        stats_(nh.advertise<tribo_rig::CollisionStats>(kCollisionStatsTopic, 10)),
        cloud_(nh.advertise<sensor_msgs::PointCloud2>("particles/cloud", 10)) {}
  void particle_states(const tribo_rig::ParticleStates& m) override {
    states_.publish(m);
    cloud_pending_ = true;  // the cloud goes out with the states, built by the node from the beads
  }
  // the laser sensor is the shaker node's: the simulator does not publish shaker/state
  void shaker_state(const tribo_rig::ShakerState&) override {}
  void bed_charge(const tribo_rig::BedCharge& m) override { charge_.publish(m); }
  void collision_stats(const tribo_rig::CollisionStats& m) override { stats_.publish(m); }
  bool take_cloud() {
    const bool pending = cloud_pending_;
    cloud_pending_ = false;
    return pending;
  }
  ros::Publisher& cloud() { return cloud_; }
  ros::Publisher& states() { return states_; }
  ros::Publisher& charge() { return charge_; }
  ros::Publisher& stats() { return stats_; }

 private:
  ros::Publisher states_, charge_, stats_, cloud_;
  bool cloud_pending_ = false;
};

// $ROS_HOME, else ~/.ros, as roslaunch uses them
std::string ros_home() {
  if (const char* home = std::getenv("ROS_HOME")) return home;
  if (const char* user = std::getenv("HOME")) return std::string(user) + "/.ros";
  return ".";
}

class Simulator {
 public:
  Simulator(ros::NodeHandle& nh, ros::NodeHandle& pnh) : nh_(nh), sink_(nh) {
    std::vector<Override> overrides;
    add_override(pnh, "bed_mass", "bed.mass", overrides);
    add_override(pnh, "seed", "bed.seed", overrides);
    add_override(pnh, "duration", "run.duration", overrides);
    config_ = load_node_config(nh, kNode, overrides, true);
    real_time_cap_ = checked_param(pnh, kNode, "pace", 0.0, 0.0, 1e6, "(real-time factor cap, 0 = as fast as possible)");
    pnh.param<std::string>("checkpoint", checkpoint_in_, "");
    // where a step guard's fault leaves the state one step before (default: the ROS log directory's parent)
    pnh.param<std::string>("fault_checkpoint", fault_checkpoint_, ros_home() + "/checkpoint.before_fault");
    // periodic checkpoints of the running bed (docs/faults.md), the one before kept as .previous; 0: none
    checkpoint_every_ = checked_param(pnh, kNode, "checkpoint_every", 10.0, 0.0, 1e6, "s of sim time (0: none)");
    pnh.param<std::string>("checkpoint_path", checkpoint_path_, ros_home() + "/simulator.checkpoint");
    pnh.param<bool>("wait_for_shaker", wait_for_shaker_, false);
    std::string topics;
    pnh.param<std::string>("wait_for_subscribers", topics, "");
    std::istringstream words(topics);
    for (std::string t; words >> t;) wait_topics_.push_back(t);
    wait_timeout_ = checked_param(pnh, kNode, "wait_timeout", 30.0, 0.0, 3600.0, "s of wall time");

    clock_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    markers_ = nh.advertise<visualization_msgs::MarkerArray>("rig/markers", 1, true);
    drive_sub_ = nh.subscribe("shaker/drive", 10000, &Simulator::on_drive, this);  // every drive, even at 1 kHz
    if (wait_for_shaker_) {
      // Lockstep with the shaker: it gives a command taken at its sim time s the t0 s + command_lead, so
      // staying less than the lead ahead of the shaker's last sample, no drive arrives for a time already
      // stepped past (else it is applied from now, and the plate would not be where shaker/state says).
      nh.param<double>("shaker/command_lead", shaker_lead_, 0.02);
      const double sample_period = config_.shaker_state_rate > 0 ? 1 / config_.shaker_state_rate : INFINITY;
      if (sample_period + 1e-3 < shaker_lead_) {
        shaker_sub_ = nh.subscribe("shaker/state", 100, &Simulator::on_shaker_state, this);
        lockstep_ = true;
      } else {
        ROS_WARN("%s: not in lockstep with the shaker: its samples (output.shaker_state_rate %g Hz) are too far "
                 "apart for its command lead (%g s); a command may then take effect late",
                 kNode, config_.shaker_state_rate, shaker_lead_);
      }
    }
    reset_srv_ = pnh.advertiseService("reset", &Simulator::on_reset, this);
    checkpoint_srv_ = pnh.advertiseService("save_checkpoint", &Simulator::on_save_checkpoint, this);
  }

  // A step guard found the state wrong: say what and where, keep the state one step before, end with 1
  // (rig.launch then ends the launch, and rosbag record closes its bag).
  int stop_on_fault(const StepFault& fault) {
    outputs_->emit(step_, *system_, sink_);  // the faulty state is published too: a bag shows it
    ROS_FATAL("%s: stopped by a guard: %s", kNode, fault.message().c_str());
    const std::string path = fault_checkpoint_;
    try {
      stepper_->write_state_before_fault(path);
      ROS_FATAL("%s: the state one step before: %s", kNode, path.c_str());
    } catch (const std::runtime_error& e) {
      ROS_FATAL("%s: %s", kNode, e.what());
    }
    return 1;
  }

  void save_periodic_checkpoint() {
    std::ostringstream text;
    system_->save(text);
    try {
      write_file_atomically(checkpoint_path_, text.str(), true);
    } catch (const std::runtime_error& e) {
      ROS_ERROR("%s: %s", kNode, e.what());  // the run goes on; the previous checkpoint stays
    }
  }

  int run() {
    publish_clock(0);
    build();
    wait_for_rig();
    markers_.publish(box_markers(config_, system_->time()));
    const double dt = config_.time_step;
    const std::uint64_t total = static_cast<std::uint64_t>(std::llround(config_.duration / dt));
    const std::uint64_t clock_every = std::max<std::uint64_t>(1, std::llround(1e-3 / dt));  // 1 kHz /clock
    const std::uint64_t tf_every = config_.tf_rate > 0 ? std::max<std::uint64_t>(1, std::llround(1 / (config_.tf_rate * dt))) : 0;
    ROS_INFO("%s: %zu beads, vibrating for %.3f s of sim time (pace %s)", kNode, system_->beads().size(),
             config_.duration, real_time_cap_ > 0 ? std::to_string(real_time_cap_).c_str() : "as fast as possible");
    const auto wall_start = std::chrono::steady_clock::now();
    auto last_progress = wall_start;
    const double sim_start = system_->time();
    outputs_->emit(step_, *system_, sink_);
    publish_tf();
    const std::uint64_t checkpoint_steps =
        checkpoint_every_ > 0 ? std::max<std::uint64_t>(1, std::llround(checkpoint_every_ / config_.time_step)) : 0;
    CheckpointClock checkpoint_clock(checkpoint_steps);
    while (ros::ok() && step_ < total) {
      if (!stepper_ || guarded_ != system_.get()) {  // a new system after ~reset: guard that one
        stepper_ = std::make_unique<GuardedStepper>(*system_, StepLimits());
        guarded_ = system_.get();
      }
      const std::optional<StepFault> fault = stepper_->step();
      ++step_;
      if (fault) return stop_on_fault(*fault);
      if (checkpoint_clock.save_now(step_, system_->mid_plan())) save_periodic_checkpoint();
      outputs_->emit(step_, *system_, sink_);
      if (sink_.take_cloud()) {
        to_cloud(std::as_const(*system_).beads(), system_->time(), cloud_);  // (the const view: a look ends no flight)
        sink_.cloud().publish(cloud_);
      }
      if (tf_every && step_ % tf_every == 0) publish_tf();
      if (step_ % clock_every == 0) {
        publish_clock(system_->time());
        ros::spinOnce();  // drives, services
        if (lockstep_) hold_for_shaker(clock_every * dt);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
        if (real_time_cap_ > 0) {  // hold sim time to at most pace × wall time
          const double ahead = (system_->time() - sim_start) / real_time_cap_ - wall;
          if (ahead > 0) std::this_thread::sleep_for(std::chrono::duration<double>(ahead));
        }
        if (std::chrono::steady_clock::now() - last_progress > std::chrono::seconds(5)) {
          last_progress = std::chrono::steady_clock::now();
          ROS_INFO("%s: t = %.3f / %.3f s, real-time factor %.3f, Q = %.3f nC/g", kNode, system_->time(),
                   config_.duration, (system_->time() - sim_start) / std::max(wall, 1e-9),
                   1e6 * system_->bead_charge() / outputs_->bed_mass());
        }
      }
    }
    if (checkpoint_steps && !ros::ok()) save_periodic_checkpoint();  // shut down early: keep where it was
    publish_clock(system_->time());
    ROS_INFO("%s: done at t = %.3f s, Q = %.4f nC/g", kNode, system_->time(),
             1e6 * system_->bead_charge() / outputs_->bed_mass());
    if (shaker_holds_ > 0)
      ROS_INFO("%s: waited %.2f s of wall time for the shaker, in %ld holds", kNode, shaker_wait_, shaker_holds_);
    // let the other nodes publish their last samples (and rosbag write them) before the launch ends
    for (int k = 0; k < 10 && ros::ok(); ++k) {
      ros::spinOnce();
      ros::WallDuration(0.05).sleep();
    }
    return 0;
  }

 private:
  void build() {
    system_ = std::make_unique<DemSystem>(config_);
    if (!checkpoint_in_.empty()) {
      std::ifstream in(checkpoint_in_);
      if (!in) fatal(kNode, "parameter ~checkpoint = " + checkpoint_in_ + ": the file cannot be read");
      try {
        system_->restore(in);
      } catch (const std::exception& e) {
        fatal(kNode, "parameter ~checkpoint = " + checkpoint_in_ + ": " + e.what());
      }
      ROS_INFO("%s: resumed from %s at t = %.6f s", kNode, checkpoint_in_.c_str(), system_->time());
    } else {
      SettleReport r;
      try {
        r = build_settled_bed(*system_, config_);
      } catch (const std::runtime_error& e) {
        fatal(kNode, std::string("configuration refused: ") + config_.source + ": " + e.what());
      }
      ROS_INFO("%s: %zu beads %s after %.3f s of settling", kNode, system_->beads().size(),
               r.settled ? "settled" : "did NOT settle (settle_time_max reached)", r.duration);
    }
    step_ = static_cast<std::uint64_t>(std::llround(system_->time() / config_.time_step));
    outputs_ = std::make_unique<RigOutputs>(config_, *system_);
  }

  // Nothing is lost at the start: before the first step, wait (wall time) for the shaker's drive (and, in
  // lockstep, its first sample) and for the subscribers the launch file names (the electrometer, rosbag record).
  void wait_for_rig() {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(wait_timeout_);
    auto publisher = [&](const std::string& topic) -> ros::Publisher* {
      if (topic == kParticleStatesTopic) return &sink_.states();
      if (topic == kBedChargeTopic) return &sink_.charge();
      if (topic == kCollisionStatsTopic) return &sink_.stats();
      if (topic == "particles/cloud") return &sink_.cloud();
      if (topic == "/clock" || topic == "clock") return &clock_;
      fatal(kNode, "parameter ~wait_for_subscribers names " + topic +
                       ", which the simulator does not publish; allowed: particles/states, particles/cloud, "
                       "bed/charge, collisions/stats, /clock");
    };
    while (ros::ok()) {
      std::string missing;
      if (wait_for_shaker_ && !drive_seen_) missing += " shaker/drive (the shaker node)";
      // in lockstep, a first sample too: then the shaker hears /clock and we hear it, both ways up before
      // the first hold (else a sample sent before our connection was lost, and the hold waited 5 s for it)
      if (lockstep_ && shaker_time_ == -INFINITY) missing += " shaker/state (the shaker's first sample)";
      // a topic named k times needs k subscribers (bed/charge: the electrometer and rosbag record)
      for (const std::string& t : wait_topics_) {
        const auto needed = static_cast<std::uint32_t>(std::count(wait_topics_.begin(), wait_topics_.end(), t));
        if (publisher(t)->getNumSubscribers() < needed) missing += " " + std::to_string(needed) + " subscriber(s) of " + t;
      }
      if (missing.empty()) return;
      if (ros::WallTime::now() > deadline) {
        ROS_WARN("%s: starting without:%s (waited %.0f s)", kNode, missing.c_str(), wait_timeout_);
        return;
      }
      publish_clock(0);
      ros::spinOnce();
      ros::WallDuration(0.05).sleep();
    }
  }

  void publish_clock(double t) {
    rosgraph_msgs::Clock c;
    c.clock = bag_time(t);  // ROS time 0 means "no clock yet"
    clock_.publish(c);
  }

  void publish_tf() {
    geometry_msgs::TransformStamped tf;
    tf.header.stamp = bag_time(system_->time());
    tf.header.frame_id = kRigFrame;
    tf.child_frame_id = kPlateFrame;
    tf.transform.translation.z = system_->plate().displacement;
    tf.transform.rotation.w = 1;
    tf_.sendTransform(tf);
  }

  // Before stepping `ahead` s of sim time, wait (wall time) until the shaker's samples are within its lead
  // of where that takes the bed. A shaker silent for 5 s of wall time ends the lockstep, with a warning.
  void hold_for_shaker(double ahead) {
    const double needed = system_->time() + ahead - shaker_lead_;
    if (shaker_time_ >= needed) return;
    const ros::WallTime start = ros::WallTime::now();
    ros::WallTime last_news = start;
    double seen = shaker_time_;
    while (ros::ok() && shaker_time_ < needed) {
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.001));
      const ros::WallTime now = ros::WallTime::now();
      if (shaker_time_ > seen) {
        seen = shaker_time_;
        last_news = now;
      } else if ((now - last_news).toSec() > 5.0) {
        ROS_WARN("%s: no shaker/state for 5 s of wall time (last at t = %.6f s); going on without the shaker's "
                 "lockstep: a command may now take effect late", kNode, shaker_time_);
        lockstep_ = false;
        break;
      }
    }
    ++shaker_holds_;
    shaker_wait_ += (ros::WallTime::now() - start).toSec();
  }

  // A sample counts only once every drive the shaker had published by then has arrived: the two topics
  // come over two connections, which a loaded machine can read out of order (the load test saw a sample
  // overtake the drive published before it, and the drive arrive 18 ms late).
  void on_shaker_state(const tribo_rig::ShakerState& msg) {
    pending_samples_.push_back({msg.header.stamp.toSec(), msg.drives_published});  // (bag_time: ≤ 1 ns late)
    confirm_samples();
  }
  void confirm_samples() {
    while (!pending_samples_.empty() && pending_samples_.front().second <= drives_received_) {
      shaker_time_ = std::max(shaker_time_, pending_samples_.front().first);
      pending_samples_.pop_front();
    }
  }

  void on_drive(const tribo_rig::ShakerDrive& msg) {
    drive_seen_ = true;
    // the publisher numbers its messages from 0: this one was the shaker's (seq + 1)th (a latched drive
    // that stands for earlier ones counts for them)
    drives_received_ = std::max<std::uint32_t>(drives_received_, msg.header.seq + 1);
    confirm_samples();
    ShakerDrive d = from_msg(msg);
    const double now = system_ ? system_->time() : 0.0;
    if (!system_) return;
    const ShakerDrive& in_force = system_->shaker().latest();
    if (d.t0 == in_force.t0 && d.enabled == in_force.enabled && d.frequency == in_force.frequency &&
        d.amplitude == in_force.amplitude && d.phase == in_force.phase && d.ramp_duration == in_force.ramp_duration)
      return;  // the drive in force (e.g. the shaker's latched initial drive, the one of rig.yaml)
    if (d.t0 < now) {
      // late (the shaker sets t0 ahead by its command lead): continue the phase from now instead
      ROS_WARN("%s: shaker/drive for t0 = %.6f s arrived at t = %.6f s; applied from now", kNode, d.t0, now);
      d = system_->shaker().continued(now, d.enabled, d.frequency, d.amplitude, d.ramp_duration);
    }
    if (d.t0 < system_->shaker().latest().t0) return;  // older than the one in force
    system_->apply_drive(d);
  }

  bool on_reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    // a fresh settled bed (same seed: the same bed), charges at q0, from the current sim time on,
    // under the drive in force: sim time never runs backwards
    const double now = system_->time();
    const std::vector<ShakerDrive> drives = system_->shaker().drives();
    auto fresh = std::make_unique<DemSystem>(config_);
    build_settled_bed(*fresh, config_);
    for (const ShakerDrive& d : drives) {
      if (d.t0 > 0) fresh->apply_drive(d);
    }
    const double shift = fresh->shaker().at(now).displacement - fresh->shaker().at(0).displacement;
    for (double& z : fresh->beads().z) z += shift;
    fresh->set_time(now);
    system_ = std::move(fresh);
    outputs_ = std::make_unique<RigOutputs>(config_, *system_);
    res.success = true;
    res.message = "bed rebuilt and settled; charges at q0; continuing from t = " + std::to_string(now) + " s";
    ROS_INFO("%s: reset: %s", kNode, res.message.c_str());
    return true;
  }

  bool on_save_checkpoint(tribo_rig::SaveCheckpoint::Request& req, tribo_rig::SaveCheckpoint::Response& res) {
    std::string path = req.path;
    if (path.empty()) {
      std::ostringstream name;
      name << "checkpoint_" << std::fixed << system_->time() << ".txt";
      path = name.str();
    }
    std::ofstream out(path);
    if (out) system_->save(out);
    out.close();
    res.path = path;
    res.success = static_cast<bool>(out);
    res.message = res.success ? "wrote " + path : "cannot write " + path;
    if (res.success)
      ROS_INFO("%s: %s", kNode, res.message.c_str());
    else
      ROS_ERROR("%s: %s", kNode, res.message.c_str());
    return true;
  }

  ros::NodeHandle& nh_;
  RigConfig config_;
  double real_time_cap_ = 0;
  std::string checkpoint_in_, fault_checkpoint_, checkpoint_path_;
  double checkpoint_every_ = 10;  // s of sim time
  bool wait_for_shaker_ = false, drive_seen_ = false;
  bool lockstep_ = false;                  // hold_for_shaker
  double shaker_lead_ = 0.02;              // s of sim time, the shaker's ~command_lead
  double shaker_time_ = -INFINITY;         // s of sim time, the last shaker/state sample confirmed
  std::deque<std::pair<double, std::uint32_t>> pending_samples_;  // (s, drives published by then), unconfirmed
  std::uint32_t drives_received_ = 0;      // shaker/drive messages the shaker had published by the last one received
  double shaker_wait_ = 0;                 // s of wall time spent waiting for the shaker
  long shaker_holds_ = 0;
  ros::Subscriber shaker_sub_;
  std::vector<std::string> wait_topics_;
  double wait_timeout_ = 30;
  std::unique_ptr<DemSystem> system_;
  std::unique_ptr<GuardedStepper> stepper_;  // the step guards, on system_
  const DemSystem* guarded_ = nullptr;       // the system stepper_ guards
  std::unique_ptr<RigOutputs> outputs_;
  std::uint64_t step_ = 0;
  PublisherSink sink_;
  sensor_msgs::PointCloud2 cloud_;
  ros::Publisher clock_, markers_;
  ros::Subscriber drive_sub_;
  ros::ServiceServer reset_srv_, checkpoint_srv_;
  tf2_ros::TransformBroadcaster tf_;
};

}  // namespace
}  // namespace tribo

int main(int argc, char** argv) {
  ros::init(argc, argv, "simulator");
  ros::NodeHandle nh, pnh("~");
  tribo::Simulator simulator(nh, pnh);
  return simulator.run();
}
