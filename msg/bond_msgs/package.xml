<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>bond_msgs</name>
  <version>0.1.0</version>
  <description>bond_msgs/Status with the ROS 2 Jazzy layout (the subset srgnav uses), for rclpy setups without bond_core: the standard package and type names, so that it interoperates on the wire with Nav2's lifecycle manager. Built only where no bond_msgs is installed.</description>
  <maintainer email="srgnav@example.org">srgnav developers</maintainer>
  <license>MIT OR Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>std_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
