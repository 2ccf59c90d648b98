<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>stance_optimizer</name>
  <version>0.1.0</version>
  <description>Variable design for the stance controller: objective posture, u_ff search and CMA-ES gain design, with episode workers over ROS 2 services.</description>
  <maintainer email="stance@localhost">stance developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>stance_sim</exec_depend>
  <exec_depend>stance_controller</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
