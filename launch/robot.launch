<!-- Camera to robot: a 360-degree camera (Ricoh Theta Z1 over USB, as a V4L2 device), a video file or an
     image folder through the whole pipeline to the robot's joint_command.
     roslaunch diffusion_facilitator robot.launch device:=/dev/video0 joint_command:=/arm_controller/command
     Another camera driver instead of capture_node (its image topic; raw or, with image_transport compressed,
     its /compressed stream):
     roslaunch diffusion_facilitator robot.launch camera:=false image:=/theta/image_raw
     Without a robot (a video, the robot model in rviz): simulated_robot:=true rviz:=true (see docs/ros.md)
     The robot sits in the facilitator's seat (facilitator_azimuth) and drives its own generated pose
     (closed loop) from the trained checkpoint. -->
<launch>
  <arg name="camera" default="true" doc="true: capture_node reads `device`; false: frames come from another driver on `image`"/>
  <arg name="image" default="image_raw" doc="base topic of the frames (capture_node publishes image_raw, image_raw/compressed and camera_info)"/>
  <arg name="image_transport" default="raw" doc="raw | compressed: the stream of `image` read"/>
  <arg name="simulated_robot" default="false" doc="false: the robot's driver owns joint_states and follows joint_command; true: retarget_node publishes joint_states (no robot, rviz)"/>
  <arg name="joint_command" default="joint_command" doc="topic of the robot's targets (trajectory_msgs/JointTrajectory), e.g. a JointTrajectoryController's command"/>
  <arg name="device" default="/dev/video0" doc="V4L2 device (or number), video file or image folder"/>
  <arg name="rate" default="29.97" doc="frames per second for files and folders (a camera runs at its own)"/>
  <arg name="loop" default="false"/>
  <arg name="width" default="1920"/>
  <arg name="height" default="960"/>
  <arg name="checkpoint" default="$(find diffusion_facilitator)/runs/main/policy_keypoints" doc="a trained checkpoint (the main job writes this one), or no_motion with facilitator_source:=observed"/>
  <arg name="conditioning" default="plotted"/>
  <arg name="pose_backend" default=""/>
  <arg name="pose_config" default=""/>
  <arg name="keypoints" default=""/>
  <arg name="retarget_config" default="$(find diffusion_facilitator)/config/retarget.yaml"/>
  <arg name="facilitator_azimuth" default="0.0" doc="azimuth (rad) at which the camera sees the robot's (= the facilitator's) seat"/>
  <arg name="facilitator_source" default="generated" doc="generated: the robot in the facilitator's seat drives its own pose (closed loop); observed: it moves the facilitator the camera sees"/>
  <arg name="hold_rate" default="10.0" doc="Hz of the held pose while no action arrives (0: never)"/>
  <arg name="queue_size" default="2" doc="frames pose_node queues (small: a live camera's stale frames are dropped)"/>
  <arg name="rviz" default="false"/>

  <arg name="nodelets" default="true" doc="true: capture_node and pose_node run as nodelets in one manager (perception_manager), frames pass as shared pointers; false: separate processes (each frame serialised and copied between them)"/>
  <arg name="in_manager" value="$(eval camera and nodelets)"/>

  <group if="$(arg camera)" ns="capture_node">
    <param name="source" value="$(arg device)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="loop" value="$(arg loop)"/>
    <param name="width" value="$(arg width)"/>
    <param name="height" value="$(arg height)"/>
  </group>
  <node if="$(eval camera and not nodelets)" pkg="diffusion_facilitator" type="capture_node" name="capture_node" output="screen" required="true"/>
  <node if="$(arg in_manager)" pkg="nodelet" type="nodelet" name="perception_manager" args="manager" output="screen" required="true"/>
  <node if="$(arg in_manager)" pkg="nodelet" type="nodelet" name="capture_node" args="load diffusion_facilitator/capture perception_manager" output="screen" required="true"/>

  <arg name="policy_decisions" default="worker" doc="worker: a chunked policy decides on a worker thread while frames execute the current chunk; inline: the due frame waits"/>

  <include file="$(find diffusion_facilitator)/launch/pipeline.launch">
    <arg name="checkpoint" value="$(arg checkpoint)"/>
    <arg name="policy_decisions" value="$(arg policy_decisions)"/>
    <arg name="conditioning" value="$(arg conditioning)"/>
    <arg name="pose_backend" value="$(arg pose_backend)"/>
    <arg name="pose_config" value="$(arg pose_config)"/>
    <arg name="keypoints" value="$(arg keypoints)"/>
    <arg name="image" value="$(arg image)"/>
    <arg name="image_transport" value="$(arg image_transport)"/>
    <arg name="simulated_robot" value="$(arg simulated_robot)"/>
    <arg name="joint_command" value="$(arg joint_command)"/>
    <arg name="retarget_config" value="$(arg retarget_config)"/>
    <arg name="facilitator_azimuth" value="$(arg facilitator_azimuth)"/>
    <arg name="facilitator_source" value="$(arg facilitator_source)"/>
    <arg name="hold_rate" value="$(arg hold_rate)"/>
    <arg name="queue_size" value="$(arg queue_size)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="nodelet_manager" value="$(eval 'perception_manager' if in_manager else '')"/>
  </include>
</launch>
