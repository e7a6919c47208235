<?xml version="1.0"?>
<package format="2">
  <name>robohop_ros</name>
  <version>0.1.0</version>
  <description>RoboHop segment-based topological navigation on ROS 1: robohop_navigator, robohop_sim, teach-run bags.</description>
  <maintainer email="robohop@example.org">robohop</maintainer>
  <license>see the robohop repository</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>rosbag_storage</depend>
  <export><build_type>cmake</build_type></export>
</package>
