// shaker: signal generator + amplifier + shaker + laser sensor (docs/rig.md). Owns the motion law: publishes
// shaker/drive (latched) whenever it changes, and shaker/state (the laser sensor, latched) at output.shaker_state_rate
// in sim time; refuses a command outside the envelope, or with NaN, negative or zero values, with the
// reason, leaving the drive as it was. Health on /diagnostics.
#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_srvs/Trigger.h>

#include <optional>

#include <tribo_rig/SetDrive.h>
#include <tribo_rig/ShakerDrive.h>
#include <tribo_rig/ShakerState.h>

#include "core/config.h"
#include "core/shaker.h"
#include "core/shaker_controller.h"
#include "ros/node_config.h"
#include "ros/msg_conversion.h"
#include "ros/rig_outputs.h"

namespace tribo {
namespace {

const char* const kNode = "shaker";

// Each command gets its log line while commands come slowly (a lab user at a terminal). A client commanding
// faster, up to the 1 kHz of test/ros/load.test, gets one summary line per second of wall time instead: a
// log line per command would cost roslaunch and rosout more than the commands cost the rig. Nothing is
// hidden: every change is on shaker/drive, every refusal's reason in its service reply and on /diagnostics.
class CommandLog {
 public:
  void log(bool accepted, const std::string& what) {
    const ros::WallTime now = ros::WallTime::now();
    if ((now - second_start_).toSec() >= 1.0) {
      if (accepted_unlogged_ + refused_unlogged_ > 0)
        ROS_INFO("%s: %ld more changes and %ld more refusals in the last second, not logged one by one",
                 kNode, accepted_unlogged_, refused_unlogged_);
      second_start_ = now;
      logged_ = accepted_unlogged_ = refused_unlogged_ = 0;
    }
    if (logged_ < kLinesPerSecond) {
      ++logged_;
      if (accepted) ROS_INFO("%s: %s", kNode, what.c_str());
      else ROS_WARN("%s: refused %s; the drive is unchanged", kNode, what.c_str());
    } else {
      ++(accepted ? accepted_unlogged_ : refused_unlogged_);
    }
  }

 private:
  static constexpr long kLinesPerSecond = 10;
  ros::WallTime second_start_;
  long logged_ = 0, accepted_unlogged_ = 0, refused_unlogged_ = 0;
};

// The node: services and /clock in, shaker/drive and shaker/state out, the core ShakerController between.
class ShakerNode {
 public:
  ShakerNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) : updater_(nh, pnh) {
    const RigConfig config = load_node_config(nh, kNode);
    state_rate_ = config.shaker_state_rate;
    gravity_ = config.gravity;
    const double lead = checked_param(pnh, kNode, "command_lead", 0.02, 0.0, 10.0, "s of sim time");
    shaker_.emplace(config, lead, static_cast<unsigned>(config.seed) + 17u);
    // a queue, not 1: a client commanding at 1 kHz must not have a drive dropped on its way (test/ros/load.test)
    drive_pub_ = nh.advertise<tribo_rig::ShakerDrive>("shaker/drive", 10000, true);
    // latched: a subscriber that connects late (the simulator's lockstep) gets the last sample at once
    state_pub_ = nh.advertise<tribo_rig::ShakerState>(kShakerStateTopic, 1000, true);
    clock_sub_ = nh.subscribe("/clock", 100, &ShakerNode::on_clock, this);
    set_srv_ = nh.advertiseService("shaker/set_drive", &ShakerNode::on_set_drive, this);
    start_srv_ = nh.advertiseService("shaker/start", &ShakerNode::on_start, this);
    stop_srv_ = nh.advertiseService("shaker/stop", &ShakerNode::on_stop, this);
    updater_.setHardwareID("virtual mini-shaker");
    updater_.add("shaker drive", this, &ShakerNode::diagnose);
    drive_pub_.publish(to_msg(shaker_->motion().latest()));
    drives_published_ = 1;
  }

 private:
  // the laser sensor: every sample time k/rate up to the new sim time, in order
  void on_clock(const rosgraph_msgs::Clock& c) {
    now_ = c.clock.toSec();
    update_diagnostics();
    updater_.update();
    if (state_rate_ <= 0) return;
    const double period = 1.0 / state_rate_;
    while (true) {
      const double t = next_sample_ * period;
      if (t > now_ + 1e-12) break;
      tribo_rig::ShakerState msg = to_msg(shaker_->sense(t), t, gravity_);
      msg.header.stamp = bag_time(t);
      msg.drives_published = drives_published_;
      state_pub_.publish(msg);
      ++next_sample_;
    }
  }

  // publishes an accepted change; logs both; /diagnostics at once, at most 10 times per second of wall time
  void report(const DriveChange& change, const char* what) {
    if (change.accepted) {
      drive_pub_.publish(to_msg(change.drive));
      ++drives_published_;
    }
    log_.log(change.accepted, change.accepted ? change.reason : std::string(what) + ": " + change.reason);
    diagnostics_pending_ = true;
    update_diagnostics();
  }

  // the news of a change on /diagnostics at once, unless it went out less than 0.1 s ago: then at the
  // first /clock after that
  void update_diagnostics() {
    const ros::WallTime now = ros::WallTime::now();
    if (diagnostics_pending_ && (now - last_forced_update_).toSec() >= 0.1) {
      last_forced_update_ = now;
      diagnostics_pending_ = false;
      updater_.force_update();
    }
  }

  bool on_set_drive(tribo_rig::SetDrive::Request& req, tribo_rig::SetDrive::Response& res) {
    const DriveChange change = shaker_->set_drive({req.t0, req.frequency, req.amplitude, req.ramp_duration}, now_);
    report(change, "set_drive");
    res.accepted = change.accepted;
    res.reason = change.accepted ? "" : change.reason;
    res.drive = to_msg(shaker_->motion().latest());
    return true;
  }

  bool on_start(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    const DriveChange change = shaker_->start(now_);
    report(change, "start");
    res.success = change.accepted;
    res.message = change.reason;
    return true;
  }

  bool on_stop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    const DriveChange change = shaker_->stop(now_);
    report(change, "stop");
    res.success = change.accepted;
    res.message = change.reason;
    return true;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    const ShakerDrive& d = shaker_->motion().latest();
    if (shaker_->refusals() > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "last command refused: " + shaker_->last_refusal());
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, d.enabled ? "driving" : "stopped");
    stat.add("enabled", d.enabled);
    stat.add("frequency (Hz)", d.frequency);
    stat.add("amplitude (m)", d.amplitude);
    stat.add("t0 (s)", d.t0);
    stat.add("refused commands", shaker_->refusals());
    stat.add("last event", shaker_->last_event());
  }

  std::optional<ShakerController> shaker_;
  double state_rate_ = 0, gravity_ = 9.81;  // Hz of sim time, m/s^2
  double now_ = 0;
  std::uint64_t next_sample_ = 0;
  std::uint32_t drives_published_ = 0;  // shaker/drive messages so far, carried by every shaker/state
  diagnostic_updater::Updater updater_;
  ros::WallTime last_forced_update_;
  bool diagnostics_pending_ = false;
  CommandLog log_;
  ros::Publisher drive_pub_, state_pub_;
  ros::Subscriber clock_sub_;
  ros::ServiceServer set_srv_, start_srv_, stop_srv_;
};

}  // namespace
}  // namespace tribo

int main(int argc, char** argv) {
  ros::init(argc, argv, "shaker");
  ros::NodeHandle nh, pnh("~");
  tribo::ShakerNode shaker(nh, pnh);
  ros::spin();
  return 0;
}
