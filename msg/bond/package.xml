<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>bond</name>
  <version>0.1.0</version>
  <description>bond/msg/Status with the ROS 2 Jazzy layout (bond_core's bond package, the subset srgnav uses), for rclpy setups without bond_core: the standard package and type names, so that it interoperates on the wire with Nav2's lifecycle manager and bondcpp. A fallback: launch_scripts/setup_ros_python.sh builds it only where neither an installed bond nor the vendored upstream one is at hand (hence its COLCON_IGNORE).</description>
  <maintainer email="srgnav@example.org">srgnav developers</maintainer>
  <license>MIT OR Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>builtin_interfaces</depend>
  <depend>std_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
