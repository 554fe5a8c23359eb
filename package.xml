<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>seated_occupant</name>
  <version>0.1.0</version>
  <description>
    Live ride-comfort estimation: a nonlinear 5-DOF seated-human model (Bae and Kang 2018) driven by
    seat-floor acceleration, ISO 2631-1 comfort metrics and seat-to-head transmissibility, with tools
    that make, replay and process rosbag2 MCAP recordings.
  </description>
  <maintainer email="maintainers@seated-occupant.invalid">seated_occupant maintainers</maintainer>
  <license>Apache-2.0</license>
  <!-- uPlot, vendored into seated_occupant/htmlpage/vendor/ and inlined into the HTML reports -->
  <license file="seated_occupant/htmlpage/vendor/uPlot.LICENSE">MIT</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <!-- /clock under use_sim_time, and the clock option of replay -->
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- Occupant files are read with YAML 1.2 rules and line numbers (seated_occupant/io/yaml12.py). -->
  <exec_depend>python3-ruamel.yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- numba compiles the integrator and filter kernels. python3-numba is the rosdistro key (Debian
       package python3-numba); rosdistro defines no pip form of it. Without ROS, pip installs numba. -->
  <exec_depend>python3-numba</exec_depend>
  <!-- Bag tools (make_bag, bag_info, the bag reader and writer; analyze identify from a bag). rosbags: message definitions, type
       hashes, reading (rosdep key python3-rosbags-pip). mcap (MCAP reading) and zstandard (chunk
       compression) have no rosdep key of their own; both are pip dependencies of mcap-ros2-support, whose
       rosdep key installs them (rosdistro rosdep/python.yaml, checked 2026-08). -->
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>mcap-ros2-support</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-sympy</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
