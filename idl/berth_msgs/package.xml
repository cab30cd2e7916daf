<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>berth_msgs</name>
  <version>0.1.0</version>
  <description>
    Berth's messages (dock detection, thrust command, thruster status, episode status) for ROS 2 users:
    colcon-build this package to echo, record and publish Berth's topics with ROS 2 tools.
    Same types as the IDL next to it, which Berth itself builds without ROS 2.
  </description>
  <maintainer email="berth@localhost">Berth maintainers</maintainer>
  <license>Apache-2.0</license>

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
