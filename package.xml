<?xml version="1.0"?>
<package format="2">
  <name>tribo_rig</name>
  <version>0.1.0</version>
  <description>Virtual rig for the triboelectric charging of vibrated granular beds: a DEM core
    (Hertz–Mindlin, charge transfer and relaxation, all-pairs Coulomb field) with ROS 1 nodes that
    mirror the lab rig (shaker, Faraday cup and electrometer), a headless runner and tools.</description>
  <maintainer email="dev@tribo-rig.invalid">tribo_rig developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2_ros</depend>
  <depend>diagnostic_updater</depend>
  <depend>diagnostic_msgs</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rviz</exec_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
</package>
