#include "ros/msg_conversion.h"

#include <sensor_msgs/point_cloud2_iterator.h>

#include <cmath>

namespace tribo {

const char* const kRigFrame = "rig";

ros::Time to_ros_time(double t) { return ros::Time(std::max(t, 0.0)); }
ros::Time bag_time(double t) { return std::max(to_ros_time(t), ros::TIME_MIN); }

void to_msg(const Beads& b, double t, tribo_rig::ParticleStates& msg) {
  const std::size_t n = b.size();
  msg.header.stamp = to_ros_time(t);
  msg.header.frame_id = kRigFrame;
  msg.radius.assign(b.radius.begin(), b.radius.end());
  msg.charge.assign(b.charge.begin(), b.charge.end());
  msg.position.resize(n);
  msg.velocity.resize(n);
  msg.angular_velocity.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    msg.position[i].x = b.x[i];
    msg.position[i].y = b.y[i];
    msg.position[i].z = b.z[i];
    msg.velocity[i].x = b.vx[i];
    msg.velocity[i].y = b.vy[i];
    msg.velocity[i].z = b.vz[i];
    msg.angular_velocity[i].x = b.wx[i];
    msg.angular_velocity[i].y = b.wy[i];
    msg.angular_velocity[i].z = b.wz[i];
  }
}

void from_msg(const tribo_rig::ParticleStates& msg, Beads& b, double density) {
  b = Beads();
  for (std::size_t i = 0; i < msg.position.size(); ++i) {
    b.add(msg.position[i].x, msg.position[i].y, msg.position[i].z, msg.radius.at(i), density);
    if (i < msg.velocity.size()) {
      b.vx[i] = msg.velocity[i].x;
      b.vy[i] = msg.velocity[i].y;
      b.vz[i] = msg.velocity[i].z;
    }
    if (i < msg.angular_velocity.size()) {
      b.wx[i] = msg.angular_velocity[i].x;
      b.wy[i] = msg.angular_velocity[i].y;
      b.wz[i] = msg.angular_velocity[i].z;
    }
    if (i < msg.charge.size()) b.charge[i] = msg.charge[i];
  }
}

void to_cloud(const Beads& b, double t, sensor_msgs::PointCloud2& cloud) {
  cloud.header.stamp = to_ros_time(t);
  cloud.header.frame_id = kRigFrame;
  sensor_msgs::PointCloud2Modifier modifier(cloud);
  modifier.setPointCloud2Fields(4, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1,
                                sensor_msgs::PointField::FLOAT32, "z", 1, sensor_msgs::PointField::FLOAT32,
                                "charge", 1, sensor_msgs::PointField::FLOAT32);
  modifier.resize(b.size());
  sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z"), q(cloud, "charge");
  for (std::size_t i = 0; i < b.size(); ++i, ++x, ++y, ++z, ++q) {
    *x = static_cast<float>(b.x[i]);
    *y = static_cast<float>(b.y[i]);
    *z = static_cast<float>(b.z[i]);
    *q = static_cast<float>(b.charge[i]);
  }
}

tribo_rig::ShakerState to_msg(const PlateState& p, double t, double gravity) {
  tribo_rig::ShakerState msg;
  msg.header.stamp = to_ros_time(t);
  msg.header.frame_id = kRigFrame;
  msg.displacement = p.displacement;
  msg.velocity = p.velocity;
  msg.acceleration = p.acceleration;
  msg.frequency = p.frequency;
  msg.amplitude = p.amplitude;
  msg.relative_acceleration = relative_acceleration(p.amplitude, p.frequency, gravity);
  return msg;
}

tribo_rig::ShakerDrive to_msg(const ShakerDrive& d) {
  tribo_rig::ShakerDrive msg;
  msg.header.stamp = to_ros_time(d.t0);
  msg.header.frame_id = kRigFrame;
  msg.enabled = d.enabled;
  msg.frequency = d.frequency;
  msg.amplitude = d.amplitude;
  msg.phase = d.phase;
  msg.ramp_duration = d.ramp_duration;
  return msg;
}

ShakerDrive from_msg(const tribo_rig::ShakerDrive& msg) {
  ShakerDrive d;
  d.t0 = msg.header.stamp.toSec();
  d.enabled = msg.enabled;
  d.frequency = msg.frequency;
  d.amplitude = msg.amplitude;
  d.phase = msg.phase;
  d.ramp_duration = msg.ramp_duration;
  return d;
}

tribo_rig::BedCharge bed_charge_msg(const DemSystem& system, double bed_mass) {
  tribo_rig::BedCharge msg;
  msg.header.stamp = to_ros_time(system.time());
  msg.header.frame_id = kRigFrame;
  msg.bead_charge = system.bead_charge();
  msg.plate_charge = system.wall_charge()[kPlate];
  msg.side_wall_charge = system.wall_charge()[kSideWall];
  msg.lid_charge = system.wall_charge()[kLid];
  msg.bead_count = static_cast<uint32_t>(system.beads().size());
  msg.bed_mass = bed_mass;
  return msg;
}

namespace {
tribo_rig::ContactTypeStats to_msg(const ContactTypeWindow& w) {
  tribo_rig::ContactTypeStats msg;
  msg.count = static_cast<uint32_t>(w.count);
  msg.rate = w.rate;
  msg.mean_impact_speed = w.mean_impact_speed;
  msg.charge_transferred = w.mean_transferred;
  msg.charge_relaxed = w.mean_relaxed;
  return msg;
}
}  // namespace

tribo_rig::CollisionStats to_msg(const WindowStats& stats, double t) {
  tribo_rig::CollisionStats msg;
  msg.header.stamp = to_ros_time(t);
  msg.header.frame_id = kRigFrame;
  msg.window = stats.window;
  msg.bead_bead = to_msg(stats.type[kBeadBead]);
  msg.bead_plate = to_msg(stats.type[kBeadPlate]);
  msg.bead_side_wall = to_msg(stats.type[kBeadSideWall]);
  msg.bead_lid = to_msg(stats.type[kBeadLid]);
  return msg;
}

tribo_rig::ElectrometerReading to_msg(const ElectrometerReading& r) {
  tribo_rig::ElectrometerReading msg;
  msg.header.stamp = bag_time(r.time);
  msg.header.frame_id = kRigFrame;
  msg.charge = r.charge;
  msg.specific_charge = r.specific_charge;
  msg.bed_mass = r.bed_mass;
  msg.range = r.range;
  msg.overrange = r.overrange;
  msg.valid = r.valid;
  return msg;
}

}  // namespace tribo
