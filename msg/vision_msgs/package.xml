<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>vision_msgs</name>
  <version>0.1.0</version>
  <description>The subset of vision_msgs 4.x (ROS 2 Jazzy) that srgnav uses: 3D detections and label info, with the standard package, type and field names so that it interoperates on the wire with a real vision_msgs. A fallback: launch_scripts/setup_ros_python.sh builds it only where neither an installed vision_msgs nor the vendored upstream one is at hand (hence its COLCON_IGNORE).</description>
  <maintainer email="srgnav@example.org">srgnav developers</maintainer>
  <license>MIT OR Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
