// Every conversion between core types and tribo_rig messages, in one place.
#pragma once

#include <sensor_msgs/PointCloud2.h>
#include <tribo_rig/BedCharge.h>
#include <tribo_rig/CollisionStats.h>
#include <tribo_rig/ElectrometerReading.h>
#include <tribo_rig/ParticleStates.h>
#include <tribo_rig/ShakerDrive.h>
#include <tribo_rig/ShakerState.h>

#include "core/beads.h"
#include "core/collision_window.h"
#include "core/dem.h"
#include "core/electrometer.h"
#include "core/shaker.h"

namespace tribo {

extern const char* const kRigFrame;  // "rig": the plate's mean position, z up

// Sim time as ros::Time; ROS cannot stamp a bag entry at 0, so bag entries use bag_time().
ros::Time to_ros_time(double t);
ros::Time bag_time(double t);

void to_msg(const Beads& beads, double t, tribo_rig::ParticleStates& msg);
void from_msg(const tribo_rig::ParticleStates& msg, Beads& beads, double density);
// particles/cloud for rviz: x, y, z (m) and charge (C) as float32, in the rig frame
void to_cloud(const Beads& beads, double t, sensor_msgs::PointCloud2& cloud);
tribo_rig::ShakerState to_msg(const PlateState& plate, double t, double gravity);
tribo_rig::ElectrometerReading to_msg(const ElectrometerReading& reading);
tribo_rig::ShakerDrive to_msg(const ShakerDrive& drive);
ShakerDrive from_msg(const tribo_rig::ShakerDrive& msg);
// The bed's charge and the wall accounts; bed_mass (kg): the bed's mass m_b.
tribo_rig::BedCharge bed_charge_msg(const DemSystem& system, double bed_mass);
tribo_rig::CollisionStats to_msg(const WindowStats& stats, double t);

}  // namespace tribo
