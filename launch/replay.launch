<!-- A recorded session bag through the whole pipeline to robot_state_publisher, on the bag's clock.
     roslaunch diffusion_facilitator replay.launch bag:=session.bag keypoints:=SESSION_FOLDER rviz:=true
     The bag needs the frames on image_raw/compressed ("bgr8; jpeg compressed bgr8") or image_raw. -->
<launch>
  <arg name="bag" doc="the session bag"/>
  <arg name="rate" default="1.0" doc="playback speed factor"/>
  <arg name="loop" default="false"/>
  <arg name="start_delay" default="2.0" doc="seconds between advertising and playing, so that every node has subscribed"/>
  <arg name="topics" default="/image_raw/compressed /image_raw" doc="bag topics played (recorded people messages are not)"/>
  <arg name="input_transport" default="compressed"/>
  <arg name="checkpoint" default="no_motion"/>
  <arg name="conditioning" default="plotted"/>
  <arg name="pose_backend" default=""/>
  <arg name="pose_config" default=""/>
  <arg name="keypoints" default=""/>
  <arg name="retarget_config" default="$(find diffusion_facilitator)/config/retarget.yaml"/>
  <arg name="facilitator_azimuth" default="0.0"/>
  <arg name="hold_rate" default="10.0"/>
  <arg name="rviz" default="false"/>
  <arg name="measure_latency" default="false" doc="run latency_monitor: image -> joint_states median / p95, printed when the bag ends"/>
  <arg name="latency_output" default="" doc="CSV of the per-frame latencies (with measure_latency)"/>

  <node if="$(arg measure_latency)" pkg="diffusion_facilitator" type="latency_monitor" name="latency_monitor" output="screen">
    <param name="input_transport" value="$(arg input_transport)"/>
    <param name="output" value="$(arg latency_output)"/>
  </node>

  <param name="use_sim_time" value="true"/>
  <node unless="$(arg loop)" pkg="rosbag" type="play" name="player" output="screen"
        args="--clock -d $(arg start_delay) -r $(arg rate) $(arg bag) --topics $(arg topics)"/>
  <node if="$(arg loop)" pkg="rosbag" type="play" name="player" output="screen"
        args="--clock -l -d $(arg start_delay) -r $(arg rate) $(arg bag) --topics $(arg topics)"/>

  <include file="$(find diffusion_facilitator)/launch/pipeline.launch">
    <arg name="checkpoint" value="$(arg checkpoint)"/>
    <arg name="conditioning" value="$(arg conditioning)"/>
    <arg name="pose_backend" value="$(arg pose_backend)"/>
    <arg name="pose_config" value="$(arg pose_config)"/>
    <arg name="keypoints" value="$(arg keypoints)"/>
    <arg name="input_transport" value="$(arg input_transport)"/>
    <arg name="retarget_config" value="$(arg retarget_config)"/>
    <arg name="facilitator_azimuth" value="$(arg facilitator_azimuth)"/>
    <arg name="hold_rate" value="$(arg hold_rate)"/>
    <arg name="queue_size" value="10"/>
    <arg name="rviz" value="$(arg rviz)"/>
  </include>
</launch>
