<!-- The pipeline from frames to the robot model, shared by robot.launch and replay.launch:
     pose_node -> policy_node -> retarget_node -> robot_state_publisher, and people_view_node (-> rviz).
     Frames come in on the base topic `image` (raw, or its /compressed stream: image_transport) as a camera
     driver publishes them; the robot's targets go out on joint_command (trajectory_msgs/JointTrajectory), and,
     with simulated_robot, on joint_states too. -->
<launch>
  <arg name="checkpoint" default="no_motion" doc="checkpoint folder, or no_motion (the no-motion baseline)"/>
  <arg name="conditioning" default="plotted" doc="raw | plotted: what the no_motion baseline takes (a real checkpoint says so itself)"/>
  <arg name="pose_backend" default="" doc="pose backend (recorded, ...); empty: the one in pose_config"/>
  <arg name="pose_config" default="" doc="YAML of the pose configuration (config/pose_recorded.yaml shows the keys)"/>
  <arg name="keypoints" default="" doc="recorded backend: a session folder or a folder of OpenPose JSON"/>
  <arg name="pose_input" default="image" doc="image: keypoints from the frames; people: recorded People messages on recorded_people, checked and passed on"/>
  <arg name="image" default="image_raw" doc="base topic of the frames (a camera driver's image topic; its /compressed stream is used with image_transport compressed)"/>
  <arg name="image_transport" default="raw" doc="raw | compressed: the stream of `image` that pose_node (and a raw-conditioned policy) read"/>
  <arg name="simulated_robot" default="true" doc="true: retarget_node also publishes joint_states (replays, rviz); false: a real robot whose driver publishes joint_states follows joint_command"/>
  <arg name="joint_command" default="joint_command" doc="topic of the robot's targets (e.g. a JointTrajectoryController's command topic)"/>
  <arg name="retarget_config" default="$(find diffusion_facilitator)/config/retarget.yaml"/>
  <arg name="urdf" default="$(find diffusion_facilitator)/urdf/facilitator_robot.urdf"/>
  <arg name="facilitator_azimuth" default="0.0" doc="azimuth (rad) at which the camera sees the robot's (= the facilitator's) seat; one parameter, facilitator_seat_azimuth, for pose_node, policy_node and retarget_node"/>
  <arg name="facilitator_source" default="observed" doc="observed: the policy moves the facilitator the camera sees; generated: closed loop, the robot in the facilitator's seat drives its own generated pose (needs a plotted or keypoints checkpoint)"/>
  <arg name="closed_loop_config" default="$(find diffusion_facilitator)/config/closed_loop.yaml"/>
  <arg name="hold_rate" default="10.0" doc="Hz of the held pose while no action arrives (0: never)"/>
  <arg name="queue_size" default="2" doc="subscriber queues of pose_node and policy_node: small for a live camera (stale frames are dropped), larger for replays (every frame processed)"/>
  <arg name="policy_threads" default="1" doc="libtorch threads of a trained policy; 1 is fastest on a 2-core machine that also runs pose extraction (0: libtorch's default)"/>
  <arg name="policy_inference" default="auto" doc="auto: a trained denoiser runs on the Eigen path where the checkpoint allows it (about twice as fast as libtorch at the compact size); eigen; libtorch"/>
  <arg name="policy_guidance_scale" default="-1" doc="classifier-free guidance w of a trained policy instead of its checkpoint's (one trained with model.condition_dropout > 0; each decision then makes twice the network calls); -1 keeps the checkpoint's"/>
  <arg name="policy_mean_scale" default="-1" doc="the factor on the regressed mean of a trained policy with model.mean_residual (0..1: below 1 shrinks a wrong mean toward no motion, keeping the side it turns to); -1 keeps 1"/>
  <arg name="policy_invitation_decision" default="drawn" doc="a trained policy with model.invitation_decision: drawn (each sample its own decision from the head), shared (one draw per decision for all the samples averaged into the command), or invite / wait for every sample (a diagnostic)"/>
  <arg name="policy_decisions" default="worker" doc="worker: a chunked policy decides on a worker thread while the frames execute the current chunk; inline: the due frame waits for the decision"/>
  <arg name="nodelet_manager" default="" doc="a nodelet manager to load pose_node into (robot.launch starts one with capture_node, so frames pass without a copy); empty: pose_node runs as its own process"/>
  <arg name="rviz" default="false"/>

  <param name="robot_description" textfile="$(arg urdf)"/>
  <param name="facilitator_seat_azimuth" value="$(arg facilitator_azimuth)"/>

  <!-- pose_node's parameters, the same whether it runs as a process or as a nodelet named pose_node -->
  <group ns="pose_node">
    <param name="input" value="$(arg pose_input)"/>
    <param name="image_transport" value="$(arg image_transport)"/>
    <param name="config" value="$(arg pose_config)"/>
    <param name="backend" value="$(arg pose_backend)"/>
    <param name="keypoints" value="$(arg keypoints)"/>
    <param name="queue_size" value="$(arg queue_size)"/>
  </group>
  <node if="$(eval nodelet_manager == '')" pkg="diffusion_facilitator" type="pose_node" name="pose_node" output="screen" required="true">
    <remap from="image_raw" to="$(arg image)"/>
  </node>
  <node unless="$(eval nodelet_manager == '')" pkg="nodelet" type="nodelet" name="pose_node" args="load diffusion_facilitator/pose $(arg nodelet_manager)" output="screen" required="true">
    <remap from="image_raw" to="$(arg image)"/>
  </node>

  <node pkg="diffusion_facilitator" type="policy_node" name="policy_node" output="screen" required="true">
    <param name="checkpoint" value="$(arg checkpoint)"/>
    <param name="threads" value="$(arg policy_threads)"/>
    <param name="inference" value="$(arg policy_inference)"/>
    <param name="guidance_scale" value="$(arg policy_guidance_scale)"/>
    <param name="mean_scale" value="$(arg policy_mean_scale)"/>
    <param name="invitation_decision" value="$(arg policy_invitation_decision)"/>
    <param name="decisions" value="$(arg policy_decisions)"/>
    <param name="conditioning" value="$(arg conditioning)"/>
    <param name="image_transport" value="$(arg image_transport)"/>
    <remap from="image_raw" to="$(arg image)"/>
    <param name="queue_size" value="$(arg queue_size)"/>
    <param name="facilitator_source" value="$(arg facilitator_source)"/>
    <param name="closed_loop_config" value="$(arg closed_loop_config)"/>
  </node>

  <node pkg="diffusion_facilitator" type="retarget_node" name="retarget_node" output="screen" required="true">
    <param name="config" value="$(arg retarget_config)"/>
    <param name="hold_rate" value="$(arg hold_rate)"/>
    <param name="simulate_robot" value="$(arg simulated_robot)"/>
    <remap from="joint_command" to="$(arg joint_command)"/>
  </node>

  <node pkg="diffusion_facilitator" type="people_view_node" name="people_view_node" output="screen"/>

  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher" required="true"/>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find diffusion_facilitator)/config/facilitator.rviz"/>
</launch>
