// Configuration of the ROS nodes from the parameter server, checked exactly as the files are: the
// launch file loads config/rig.yaml into `rig` and config/charging.yaml into `charging` (relative, so
// that rigs run side by side under namespaces), and the nodes read those trees through the core's
// loader. A refused parameter stops the node with the loader's one message.
#pragma once

#include <ros/ros.h>

#include <string>
#include <vector>

#include "core/config.h"

namespace tribo {

// The rig configuration from `rig` and `charging`, with `overrides` (e.g. the launch arguments) on
// top, validated. On any error: ROS_FATAL with the message, then exit(1).
// `warn`: log the configuration's warnings (the simulator does; the instruments need not repeat them).
RigConfig load_node_config(const ros::NodeHandle& nh, const std::string& node,
                           const std::vector<Override>& overrides = {}, bool warn = false);

// A private parameter that, when set, overrides `key` of rig.yaml (e.g. ~bed_mass → bed.mass).
void add_override(const ros::NodeHandle& pnh, const std::string& param, const std::string& key,
                  std::vector<Override>& overrides);

// A private number parameter with a default and a range; out of range or not a number: ROS_FATAL and
// exit(1), naming the parameter, the value and the range.
double checked_param(const ros::NodeHandle& pnh, const std::string& node, const std::string& param,
                     double fallback, double min, double max, const std::string& unit);

// Exit with the message (after ROS_FATAL), for the nodes' refusals.
[[noreturn]] void fatal(const std::string& node, const std::string& message);

}  // namespace tribo
