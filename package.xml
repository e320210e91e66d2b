<?xml version="1.0"?>
<package format="3">
  <name>diffusion_facilitator</name>
  <version>0.1.0</version>
  <description>
    A robot facilitator of group discussions: learns a human facilitator's nonverbal pose behaviour
    from a 360-degree camera by diffusion behaviour cloning and plays it back on an upper-body robot.
  </description>
  <maintainer email="dev@diffusion-facilitator.invalid">diffusion_facilitator developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>urdf</depend>
  <depend>cv_bridge</depend>
  <depend>image_transport</depend>
  <depend>rosbag</depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
  <test_depend>rostest</test_depend>
  <!-- system libraries come from Debian: see scripts/debian-packages.txt -->
</package>
