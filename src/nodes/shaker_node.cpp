// shaker: signal generator + amplifier + shaker + laser sensor (docs/rig.md). Owns the motion law: publishes
// shaker/drive (latched) whenever it changes, and shaker/state (the laser sensor) at output.shaker_state_rate
// in sim time; refuses a command outside the envelope, or with NaN, negative or zero values, with the
// reason, leaving the drive as it was. Health on /diagnostics.
#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_srvs/Trigger.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include <tribo_rig/SetDrive.h>
#include <tribo_rig/ShakerDrive.h>
#include <tribo_rig/ShakerState.h>

#include "core/config.h"
#include "core/shaker.h"
#include "nodes/node_config.h"
#include "ros/msg_conversion.h"
#include "ros/rig_outputs.h"

namespace tribo {
namespace {

const char* const kNode = "shaker";

// Why a requested drive is refused (empty: accepted).
std::string refusal(const RigConfig& c, const tribo_rig::SetDrive::Request& r) {
  std::ostringstream why;
  if (!std::isfinite(r.t0) || !std::isfinite(r.frequency) || !std::isfinite(r.amplitude) ||
      !std::isfinite(r.ramp_duration))
    why << "every field must be a finite number (t0 " << r.t0 << " s, frequency " << r.frequency << " Hz, amplitude "
        << r.amplitude << " m, ramp_duration " << r.ramp_duration << " s)";
  else if (r.frequency <= 0)
    why << "frequency " << r.frequency << " Hz must be positive";
  else if (r.amplitude <= 0)
    why << "amplitude " << r.amplitude << " m must be positive (use shaker/stop to stop)";
  else if (r.ramp_duration < 0)
    why << "ramp_duration " << r.ramp_duration << " s must not be negative";
  else if (r.t0 < 0)
    why << "t0 " << r.t0 << " s must not be negative";
  else
    why << envelope_violation(c.envelope, r.frequency, r.amplitude, c.gravity);
  return why.str();
}

class Shaker {
 public:
  Shaker(ros::NodeHandle& nh, ros::NodeHandle& pnh) : updater_(nh, pnh) {
    config_ = load_node_config(nh, kNode);
    lead_ = checked_param(pnh, kNode, "command_lead", 0.02, 0.0, 10.0, "s of sim time");
    rng_.seed(static_cast<unsigned>(config_.seed) + 17u);
    ShakerDrive initial = config_.drive;
    initial.t0 = 0;
    motion_.apply(initial);
    drive_pub_ = nh.advertise<tribo_rig::ShakerDrive>("shaker/drive", 1, true);
    state_pub_ = nh.advertise<tribo_rig::ShakerState>(kShakerStateTopic, 1000);
    clock_sub_ = nh.subscribe("/clock", 100, &Shaker::on_clock, this);
    set_srv_ = nh.advertiseService("shaker/set_drive", &Shaker::on_set_drive, this);
    start_srv_ = nh.advertiseService("shaker/start", &Shaker::on_start, this);
    stop_srv_ = nh.advertiseService("shaker/stop", &Shaker::on_stop, this);
    updater_.setHardwareID("virtual mini-shaker");
    updater_.add("shaker drive", this, &Shaker::diagnose);
    drive_pub_.publish(to_msg(motion_.latest()));
  }

 private:
  // the laser sensor: every sample time k/rate up to the new sim time, in order
  void on_clock(const rosgraph_msgs::Clock& c) {
    now_ = c.clock.toSec();
    updater_.update();
    if (config_.shaker_state_rate <= 0) return;
    const double period = 1.0 / config_.shaker_state_rate;
    std::normal_distribution<double> noise(0.0, config_.sensor_noise);
    while (true) {
      const double t = next_sample_ * period;
      if (t > now_ + 1e-12) break;
      tribo_rig::ShakerState msg = to_msg(motion_.at(t), t, config_.gravity);
      msg.header.stamp = bag_time(t);
      if (config_.sensor_noise > 0) msg.displacement += noise(rng_);
      state_pub_.publish(msg);
      ++next_sample_;
    }
  }

  // not before now + lead (the simulator must have it in time), nor before the drive already scheduled
  double effective_t0(double requested) const {
    return std::max({requested, now_ + lead_, motion_.latest().t0});
  }

  void publish_new(const ShakerDrive& d, const std::string& what) {
    motion_.apply(d);
    drive_pub_.publish(to_msg(d));
    last_event_ = what;
    ROS_INFO("%s: %s", kNode, what.c_str());
  }

  bool on_set_drive(tribo_rig::SetDrive::Request& req, tribo_rig::SetDrive::Response& res) {
    const std::string why = refusal(config_, req);
    if (!why.empty()) {
      res.accepted = false;
      res.reason = why;
      ++refusals_;
      last_refusal_ = why;
      ROS_WARN("%s: refused set_drive: %s; the drive is unchanged", kNode, why.c_str());
    } else {
      const double t0 = effective_t0(req.t0);
      const ShakerDrive d = motion_.continued(t0, true, req.frequency, req.amplitude, req.ramp_duration);
      std::ostringstream what;
      what << "drive from t0 = " << t0 << " s: " << req.frequency << " Hz, " << req.amplitude << " m, ramp "
           << req.ramp_duration << " s";
      publish_new(d, what.str());
      res.accepted = true;
    }
    res.drive = to_msg(motion_.latest());
    updater_.force_update();
    return true;
  }

  bool on_start(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    const ShakerDrive& in_force = motion_.latest();
    const double t0 = effective_t0(0);
    const double amplitude = in_force.amplitude > 0 ? in_force.amplitude : config_.drive.amplitude;
    const double frequency = in_force.frequency > 0 ? in_force.frequency : config_.drive.frequency;
    publish_new(motion_.continued(t0, true, frequency, amplitude, config_.drive.ramp_duration),
                "started at t0 = " + std::to_string(t0) + " s");
    res.success = true;
    res.message = last_event_;
    return true;
  }

  bool on_stop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    const double t0 = effective_t0(0);
    ShakerDrive d = motion_.continued(t0, false, motion_.latest().frequency, motion_.latest().amplitude, 0);
    publish_new(d, "stopped at t0 = " + std::to_string(t0) + " s");
    res.success = true;
    res.message = last_event_;
    return true;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    const ShakerDrive& d = motion_.latest();
    if (refusals_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "last command refused: " + last_refusal_);
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, d.enabled ? "driving" : "stopped");
    stat.add("enabled", d.enabled);
    stat.add("frequency (Hz)", d.frequency);
    stat.add("amplitude (m)", d.amplitude);
    stat.add("t0 (s)", d.t0);
    stat.add("refused commands", refusals_);
    stat.add("last event", last_event_);
  }

  RigConfig config_;
  double lead_ = 0.02;  // s: a new drive starts this far ahead of the shaker's clock, so that the
                        // simulator has it before its t0
  double now_ = 0;
  std::uint64_t next_sample_ = 0;
  ShakerMotion motion_;
  std::mt19937_64 rng_;
  int refusals_ = 0;
  std::string last_refusal_, last_event_ = "initial drive from rig.yaml";
  diagnostic_updater::Updater updater_;
  ros::Publisher drive_pub_, state_pub_;
  ros::Subscriber clock_sub_;
  ros::ServiceServer set_srv_, start_srv_, stop_srv_;
};

}  // namespace
}  // namespace tribo

int main(int argc, char** argv) {
  ros::init(argc, argv, "shaker");
  ros::NodeHandle nh, pnh("~");
  tribo::Shaker shaker(nh, pnh);
  ros::spin();
  return 0;
}
