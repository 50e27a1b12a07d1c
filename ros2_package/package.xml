<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>srgnav</name>
  <version>0.1.0</version>
  <description>Object-goal navigation after the Spatial Relation Graph and GCN method: srgnav_node,
    its launch file, parameters and shipped model. The node is the Rust crate at the
    repository's root, built by cargo (rustup's toolchain on PATH).</description>
  <maintainer email="srgnav@example.org">srgnav developers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <!-- the node speaks DDS itself (RustDDS): these are for its users' tools and the launch file -->
  <exec_depend>srgnav_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
