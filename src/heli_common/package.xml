<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>heli_common</name>
  <version>0.2.0</version>
  <description>Shared ROS-free definitions: the state, control and derivative layouts, units, 3-2-1 rotations, the parameter schema and strict YAML loading, vehicle data and the TMAN-like design model, scenario data, horizons. Installs the configuration (config/).</description>
  <maintainer email="dev@heli-fc.invalid">heli-fc developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
