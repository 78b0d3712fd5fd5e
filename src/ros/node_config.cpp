#include "ros/node_config.h"

#include <xmlrpcpp/XmlRpcValue.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace tribo {
namespace {

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The parameter server's tree as YAML, so that the core's loader checks it.
YAML::Node to_yaml(XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeStruct: {
      YAML::Node map(YAML::NodeType::Map);
      for (auto it = v.begin(); it != v.end(); ++it) map[it->first] = to_yaml(it->second);
      return map;
    }
    case XmlRpc::XmlRpcValue::TypeArray: {
      YAML::Node seq(YAML::NodeType::Sequence);
      for (int i = 0; i < v.size(); ++i) seq.push_back(to_yaml(v[i]));
      return seq;
    }
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return YAML::Node(static_cast<bool>(v) ? "true" : "false");
    case XmlRpc::XmlRpcValue::TypeInt:
      return YAML::Node(std::to_string(static_cast<int>(v)));
    case XmlRpc::XmlRpcValue::TypeDouble:
      return YAML::Node(number_text(static_cast<double>(v)));
    case XmlRpc::XmlRpcValue::TypeString:
      return YAML::Node(static_cast<std::string>(v));
    default:
      return YAML::Node("(unsupported parameter type)");
  }
}

std::string param_text(XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return static_cast<bool>(v) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt: return std::to_string(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble: return number_text(static_cast<double>(v));
    case XmlRpc::XmlRpcValue::TypeString: return static_cast<std::string>(v);
    default: return "(not a single value)";
  }
}

}  // namespace

void fatal(const std::string& node, const std::string& message) {
  ROS_FATAL("%s: %s", node.c_str(), message.c_str());
  std::fprintf(stderr, "%s: %s\n", node.c_str(), message.c_str());
  std::exit(1);
}

RigConfig load_node_config(const ros::NodeHandle& nh, const std::string& node,
                           const std::vector<Override>& overrides, bool warn) {
  XmlRpc::XmlRpcValue rig, charging;
  if (!nh.getParam("rig", rig))
    fatal(node, "parameter " + nh.resolveName("rig") +
                    " is missing: load config/rig.yaml there (launch/rig.launch does: <rosparam command=\"load\">)");
  std::string rig_file = "config/rig.yaml", charging_file = "config/charging.yaml";
  nh.param("rig_file", rig_file, rig_file);
  nh.param("charging_file", charging_file, charging_file);
  const std::string rig_name = "parameter " + nh.resolveName("rig") + " (" + rig_file + ")";
  const std::string charging_name = "parameter " + nh.resolveName("charging") + " (" + charging_file + ")";
  const bool has_charging = nh.getParam("charging", charging);
  try {
    RigConfig c = load_config_trees(to_yaml(rig), rig_name,
                                    has_charging ? to_yaml(charging) : YAML::Node(YAML::NodeType::Undefined),
                                    charging_name, overrides);
    const std::string warnings = validate(c);
    if (warn && !warnings.empty()) ROS_WARN("%s: %s", node.c_str(), warnings.c_str());
    return c;
  } catch (const ConfigError& e) {
    fatal(node, std::string("configuration refused: ") + e.what());
  }
}

void add_override(const ros::NodeHandle& pnh, const std::string& param, const std::string& key,
                  std::vector<Override>& overrides) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(param, v)) return;
  const std::string text = param_text(v);
  if (text.empty()) return;  // an empty launch argument: keep the file's value
  overrides.push_back({key, text});
}

double checked_param(const ros::NodeHandle& pnh, const std::string& node, const std::string& param,
                     double fallback, double min, double max, const std::string& unit) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(param, v)) return fallback;
  double x;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) x = static_cast<double>(v);
  else if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) x = static_cast<int>(v);
  else
    fatal(node, "parameter " + pnh.resolveName(param) + " = " + param_text(v) + " is not a number; allowed: " +
                    number_text(min) + " <= value <= " + number_text(max) + " " + unit);
  if (!std::isfinite(x) || x < min || x > max)
    fatal(node, "parameter " + pnh.resolveName(param) + " = " + number_text(x) + " is out of range; allowed: " +
                    number_text(min) + " <= value <= " + number_text(max) + " " + unit);
  return x;
}

}  // namespace tribo
