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

#include <cmath>
#include <deque>
#include <utility>
#include <random>

#include <tribo_rig/BedCharge.h>
#include <tribo_rig/ElectrometerReading.h>
#include <tribo_rig/Measure.h>

#include "core/config.h"
#include "nodes/node_config.h"
#include "ros/msg_conversion.h"
#include "ros/rig_outputs.h"

namespace tribo {
namespace {

const char* const kNode = "electrometer";

class Electrometer {
 public:
  Electrometer(ros::NodeHandle& nh, ros::NodeHandle& pnh) : updater_(nh, pnh) {
    std::vector<Override> overrides;
    // ~bed_mass: a user who weighed a real bed sets it; else the mass comes with each bed/charge
    weighed_ = pnh.hasParam("bed_mass");
    // ~stream false: readings only at a pour (electrometer/measure), as in the lab protocol, where the
    // beads are in the cup only once they are poured
    pnh.param("stream", stream_, true);
    add_override(pnh, "bed_mass", "bed.mass", overrides);
    config_ = load_node_config(nh, kNode, overrides);
    e_ = config_.electrometer;
    bed_mass_ = config_.bed_mass;
    rng_.seed(static_cast<unsigned>(config_.seed) + 29u);
    reading_pub_ = nh.advertise<tribo_rig::ElectrometerReading>("electrometer/reading", 100);
    charge_sub_ = nh.subscribe(kBedChargeTopic, 100, &Electrometer::on_charge, this);
    clock_sub_ = nh.subscribe("/clock", 100, &Electrometer::on_clock, this);
    measure_srv_ = nh.advertiseService("electrometer/measure", &Electrometer::on_measure, this);
    zero_srv_ = nh.advertiseService("electrometer/zero", &Electrometer::on_zero, this);
    updater_.setHardwareID("virtual Faraday cup + electrometer");
    updater_.add("electrometer", this, &Electrometer::diagnose);
  }

 private:
  void on_charge(const tribo_rig::BedCharge& msg) {
    inputs_.push_back({msg.header.stamp.toSec(), msg.bead_charge});
    if (!weighed_ && msg.bed_mass > 0) bed_mass_ = msg.bed_mass;
    emit_due();
  }

  void on_clock(const rosgraph_msgs::Clock& c) {
    now_ = c.clock.toSec();
    updater_.update();
    emit_due();
  }

  // Readings at k/rate, each from the latest bed/charge stamped at or before it. One is emitted once the
  // bed/charge of its time (or a later one) has arrived, or, failing that, once the clock is past it by
  // the stale time (then invalid): topics arrive in no fixed order, and a reading must not use the charge
  // of an earlier instant just because the newer message was still on its way.
  void emit_due() {
    const double period = 1.0 / e_.rate;
    while (true) {
      const double t = next_reading_ * period;
      const bool arrived = !inputs_.empty() && inputs_.back().first >= t - 1e-12;
      if (t > now_ + 1e-12 && !arrived) break;
      if (!arrived && now_ < t + e_.stale_after) break;
      while (inputs_.size() > 1 && inputs_[1].first <= t + 1e-12) inputs_.pop_front();
      if (!inputs_.empty() && inputs_.front().first <= t + 1e-12) {
        true_charge_ = inputs_.front().second;
        last_input_ = inputs_.front().first;
        have_input_ = true;
      }
      last_reading_ = read(t);
      if (stream_) reading_pub_.publish(last_reading_);
      ++next_reading_;
    }
  }

  // What the instrument shows at sim time t.
  tribo_rig::ElectrometerReading read(double t) {
    tribo_rig::ElectrometerReading r;
    r.header.stamp = bag_time(t);
    r.header.frame_id = kRigFrame;
    // zeroing cancels the offset and the drift accumulated until then, not the drift after
    double q = true_charge_ + (e_.offset - zero_correction_) + e_.drift * (t - zero_time_);
    if (e_.noise > 0) q += std::normal_distribution<double>(0.0, e_.noise)(rng_);
    if (e_.resolution > 0) q = e_.resolution * std::round(q / e_.resolution);
    r.range = e_.range;
    r.overrange = std::abs(q) > e_.range;
    if (r.overrange) q = std::copysign(e_.range, q);
    r.charge = q;
    r.bed_mass = bed_mass_;
    r.specific_charge = q / bed_mass_;
    r.valid = have_input_ && t - last_input_ <= e_.stale_after;
    overranges_ += r.overrange;
    return r;
  }

  bool on_measure(tribo_rig::Measure::Request&, tribo_rig::Measure::Response& res) {
    res.reading = read(now_);
    reading_pub_.publish(res.reading);  // the pour is in the record (a bag of the lab protocol)
    ROS_INFO("%s: measured %.6g C (%.4f nC/g)%s", kNode, res.reading.charge, 1e6 * res.reading.specific_charge,
             res.reading.valid ? "" : " -- INVALID (no recent bed/charge)");
    return true;
  }

  bool on_zero(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    // the instrument's own error (offset and drift so far) is nulled; the charge in the cup is not
    zero_correction_ = e_.offset;
    zero_time_ = now_;
    res.success = true;
    res.message = "offset and drift nulled at t = " + std::to_string(now_) + " s";
    ROS_INFO("%s: %s", kNode, res.message.c_str());
    return true;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    const bool stale = !have_input_ || now_ - last_input_ > e_.stale_after;
    if (stale)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   have_input_ ? "stale input: no bed/charge for " + std::to_string(now_ - last_input_) + " s"
                               : "no bed/charge received yet");
    else if (last_reading_.overrange)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "over-range");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "reading");
    stat.add("charge (C)", last_reading_.charge);
    stat.add("specific charge (C/kg)", last_reading_.specific_charge);
    stat.add("range (C)", e_.range);
    stat.add("over-range readings", overranges_);
    stat.add("bed mass (kg)", bed_mass_);
  }

  RigConfig config_;
  ElectrometerConfig e_;
  double bed_mass_ = 1e-3;
  double true_charge_ = 0, last_input_ = 0, now_ = 0;
  double zero_correction_ = 0, zero_time_ = 0;
  bool have_input_ = false;
  bool weighed_ = false;  // ~bed_mass given
  bool stream_ = true;    // publish at electrometer.rate (false: pours only)
  std::deque<std::pair<double, double>> inputs_;  // bed/charge not yet used: (stamp s, bead charge C)
  std::uint64_t next_reading_ = 0, overranges_ = 0;
  tribo_rig::ElectrometerReading last_reading_;
  std::mt19937_64 rng_;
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
  tribo::Electrometer electrometer(nh, pnh);
  ros::spin();
  return 0;
}
