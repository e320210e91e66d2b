<!-- A recorded session bag through the whole pipeline to robot_state_publisher, on the bag's clock.
     roslaunch diffusion_facilitator replay.launch bag:=session.bag keypoints:=SESSION_FOLDER rviz:=true
     The bag needs the frames on image_raw/compressed ("bgr8; jpeg compressed bgr8") or image_raw, or,
     with pose_input:=people, its recorded keypoints (People, e.g. session_to_bag's /people):
     roslaunch diffusion_facilitator replay.launch bag:=session.bag pose_input:=people -->
<launch>
  <arg name="bag" doc="the session bag"/>
  <arg name="rate" default="1.0" doc="playback speed factor"/>
  <arg name="loop" default="false"/>
  <arg name="start_delay" default="2.0" doc="seconds between advertising and playing, so that every node has subscribed"/>
  <arg name="topics" default="/image_raw/compressed /image_raw" doc="bag topics of the frames played"/>
  <arg name="pose_input" default="image" doc="image: pose_node extracts keypoints from the frames; people: it passes on the bag's recorded keypoints"/>
  <arg name="people_topic" default="/people" doc="pose_input people: the bag's keypoints topic (People), played on recorded_people"/>
  <arg     if="$(eval pose_input == 'people')" name="played" value="$(arg topics) $(arg people_topic)"/>
  <arg unless="$(eval pose_input == 'people')" name="played" value="$(arg topics)"/>
  <arg name="image_transport" default="compressed" doc="raw | compressed: the frames' stream read"/>
  <arg name="checkpoint" default="no_motion"/>
  <arg name="conditioning" default="plotted"/>
  <arg name="pose_backend" default=""/>
  <arg name="pose_config" default=""/>
  <arg name="keypoints" default=""/>
  <arg name="retarget_config" default="$(find diffusion_facilitator)/config/retarget.yaml"/>
  <arg name="facilitator_azimuth" default="0.0" doc="azimuth (rad) at which the camera sees the robot's (= the facilitator's) seat"/>
  <arg name="facilitator_source" default="observed" doc="observed: the policy moves the recorded facilitator; generated: what the robot would have done in the facilitator's seat (closed loop)"/>
  <arg name="hold_rate" default="10.0"/>
  <arg name="policy_decisions" default="worker" doc="worker: a chunked policy decides on a worker thread while frames execute the current chunk; inline: the due frame waits"/>
  <arg name="rviz" default="false"/>
  <arg name="measure_latency" default="false" doc="run latency_monitor: image -> joint_states median / p95, printed when the bag ends"/>
  <arg name="latency_output" default="" doc="CSV of the per-frame latencies (with measure_latency)"/>

  <node if="$(arg measure_latency)" pkg="diffusion_facilitator" type="latency_monitor" name="latency_monitor" output="screen">
    <param name="image_transport" value="$(arg image_transport)"/>
    <param name="output" value="$(arg latency_output)"/>
  </node>

  <param name="use_sim_time" value="true"/>
  <!-- The recorded keypoints go to pose_node on recorded_people; it publishes people as it would from frames. -->
  <node unless="$(arg loop)" pkg="rosbag" type="play" name="player" output="screen"
        args="--clock -d $(arg start_delay) -r $(arg rate) $(arg bag) --topics $(arg played)">
    <remap if="$(eval pose_input == 'people')" from="$(arg people_topic)" to="recorded_people"/>
  </node>
  <node if="$(arg loop)" pkg="rosbag" type="play" name="player" output="screen"
        args="--clock -l -d $(arg start_delay) -r $(arg rate) $(arg bag) --topics $(arg played)">
    <remap if="$(eval pose_input == 'people')" from="$(arg people_topic)" to="recorded_people"/>
  </node>

  <include file="$(find diffusion_facilitator)/launch/pipeline.launch">
    <arg name="checkpoint" value="$(arg checkpoint)"/>
    <arg name="policy_decisions" value="$(arg policy_decisions)"/>
    <arg name="conditioning" value="$(arg conditioning)"/>
    <arg name="pose_backend" value="$(arg pose_backend)"/>
    <arg name="pose_config" value="$(arg pose_config)"/>
    <arg name="keypoints" value="$(arg keypoints)"/>
    <arg name="pose_input" value="$(arg pose_input)"/>
    <arg name="image_transport" value="$(arg image_transport)"/>
    <arg name="retarget_config" value="$(arg retarget_config)"/>
    <arg name="facilitator_azimuth" value="$(arg facilitator_azimuth)"/>
    <arg name="facilitator_source" value="$(arg facilitator_source)"/>
    <arg name="hold_rate" value="$(arg hold_rate)"/>
    <arg name="queue_size" value="10"/>
    <arg name="rviz" value="$(arg rviz)"/>
  </include>
</launch>
