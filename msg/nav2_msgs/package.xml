<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>nav2_msgs</name>
  <version>0.1.0</version>
  <description>The NavigateToPose action of nav2_msgs with the ROS 2 Jazzy (Nav2 1.3.x) layout, the only Nav2 interface srgnav uses (the standard package, type and field names, so that it talks to a real Nav2). A fallback: launch_scripts/setup_ros_python.sh builds it only where neither an installed nav2_msgs nor the vendored upstream one is at hand (hence its COLCON_IGNORE).</description>
  <maintainer email="srgnav@example.org">srgnav developers</maintainer>
  <license>MIT OR Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>builtin_interfaces</depend>
  <depend>geometry_msgs</depend>
  <depend>action_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
