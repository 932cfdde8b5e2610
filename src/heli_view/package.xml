<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>heli_view</name>
  <version>0.2.0</version>
  <description>Live view: a Foxglove WebSocket bridge that relays the running graph's topics (CDR with their ros2msg schemas), the aircraft's 3D scene in ROS frames (ENU map, FLU base_link; REP 103/105), and the Foxglove layouts, generated.</description>
  <maintainer email="dev@heli-fc.invalid">heli-fc developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>heli_common</exec_depend>
  <exec_depend>heli_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>
  <exec_depend>python3-mcap-ros2-support-pip</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosidl_runtime_py</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
