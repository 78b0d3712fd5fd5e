// electrometer: the Faraday cup and electrometer (docs/rig.md). Reads the bed's charge from bed/charge as
// the instrument would: resolution, range (over-range flag, clipped), noise, offset and drift (all zero
// by default, so a default run reads the true charge), specific charge with the bed mass of bed/charge
// (or ~bed_mass, when a user weighed the bed). A pour (electrometer/measure) is published as a reading too.
// electrometer/reading at electrometer.rate in sim time; readings are invalid when no bed/charge has
// arrived for electrometer.stale_after s. Health on /diagnostics.
#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_srvs/Trigger.h>

#include <optional>

#include <tribo_rig/BedCharge.h>
#include <tribo_rig/ElectrometerReading.h>
#include <tribo_rig/Measure.h>

#include "core/config.h"
#include "core/electrometer.h"
#include "ros/node_config.h"
#include "ros/msg_conversion.h"
#include "ros/rig_outputs.h"

namespace tribo {
namespace {

const char* const kNode = "electrometer";

// The node: bed/charge and /clock in, the core Electrometer's readings out.
class ElectrometerNode {
 public:
  ElectrometerNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) : updater_(nh, pnh) {
    std::vector<Override> overrides;
    // ~bed_mass: a user who weighed a real bed sets it; else the mass comes with each bed/charge
    const bool weighed = pnh.hasParam("bed_mass");
    add_override(pnh, "bed_mass", "bed.mass", overrides);
    // ~stream false: readings only at a pour (electrometer/measure), as in the lab protocol, where the
    // beads are in the cup only once they are poured
    pnh.param("stream", stream_, true);
    const RigConfig config = load_node_config(nh, kNode, overrides);
    meter_.emplace(config.electrometer, config.bed_mass, weighed, static_cast<unsigned>(config.seed) + 29u);
    reading_pub_ = nh.advertise<tribo_rig::ElectrometerReading>("electrometer/reading", 100);
    charge_sub_ = nh.subscribe(kBedChargeTopic, 100, &ElectrometerNode::on_charge, this);
    clock_sub_ = nh.subscribe("/clock", 100, &ElectrometerNode::on_clock, this);
    measure_srv_ = nh.advertiseService("electrometer/measure", &ElectrometerNode::on_measure, this);
    zero_srv_ = nh.advertiseService("electrometer/zero", &ElectrometerNode::on_zero, this);
    updater_.setHardwareID("virtual Faraday cup + electrometer");
    updater_.add("electrometer", this, &ElectrometerNode::diagnose);
  }

 private:
  void on_charge(const tribo_rig::BedCharge& msg) {
    meter_->input(msg.header.stamp.toSec(), msg.bead_charge, msg.bed_mass);
    publish_due();
  }

  void on_clock(const rosgraph_msgs::Clock& c) {
    now_ = c.clock.toSec();
    updater_.update();
    publish_due();
  }

  void publish_due() {
    for (const ElectrometerReading& r : meter_->due(now_))
      if (stream_) reading_pub_.publish(to_msg(r));
  }

  bool on_measure(tribo_rig::Measure::Request&, tribo_rig::Measure::Response& res) {
    res.reading = to_msg(meter_->measure(now_));
    reading_pub_.publish(res.reading);  // the pour is in the record (a bag of the lab protocol)
    ROS_INFO("%s: measured %.6g C (%.4f nC/g)%s", kNode, res.reading.charge, 1e6 * res.reading.specific_charge,
             res.reading.valid ? "" : " -- INVALID (no recent bed/charge)");
    return true;
  }

  bool on_zero(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    // the instrument's own error (offset and drift so far) is nulled; the charge in the cup is not
    meter_->zero(now_);
    res.success = true;
    res.message = "offset and drift nulled at t = " + std::to_string(now_) + " s";
    ROS_INFO("%s: %s", kNode, res.message.c_str());
    return true;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    const ElectrometerReading& last = meter_->last_reading();
    if (meter_->stale(now_))
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   meter_->has_input() ? "stale input: no bed/charge for " +
                                             std::to_string(now_ - meter_->last_input_time()) + " s"
                                       : "no bed/charge received yet");
    else if (last.overrange)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "over-range");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "reading");
    stat.add("charge (C)", last.charge);
    stat.add("specific charge (C/kg)", last.specific_charge);
    stat.add("range (C)", meter_->config().range);
    stat.add("over-range readings", meter_->overranges());
    stat.add("bed mass (kg)", meter_->bed_mass());
  }

  std::optional<Electrometer> meter_;
  bool stream_ = true;  // publish at electrometer.rate (false: pours only)
  double now_ = 0;
  diagnostic_updater::Updater updater_;
  ros::Publisher reading_pub_;
  ros::Subscriber charge_sub_, clock_sub_;
  ros::ServiceServer measure_srv_, zero_srv_;
};

}  // namespace
}  // namespace tribo

int main(int argc, char** argv) {
  ros::init(argc, argv, "electrometer");
  ros::NodeHandle nh, pnh("~");
  tribo::ElectrometerNode electrometer(nh, pnh);
  ros::spin();
  return 0;
}
