<?xml version="1.0"?>
<!-- An upper-body facilitator robot: a torso on a fixed base, a head with pan and tilt, and two arms with
     shoulder pitch, shoulder roll and elbow. Frames follow REP-103 (x forward, y left, z up); every joint
     angle is zero with the arms hanging and the head looking straight ahead. Limits (radians, rad/s) are
     the ones retarget_node clamps to. Check with: check_urdf urdf/facilitator_robot.urdf -->
<robot name="facilitator_robot">
  <material name="body_blue"><color rgba="0.25 0.45 0.75 1"/></material>
  <material name="joint_grey"><color rgba="0.55 0.55 0.58 1"/></material>
  <material name="skin"><color rgba="0.93 0.78 0.65 1"/></material>
  <material name="dark"><color rgba="0.1 0.1 0.12 1"/></material>

  <!-- base_link: on the seat, under the middle of the torso. -->
  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.16" length="0.04"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="torso_fixed" type="fixed">
    <parent link="base_link"/>
    <child link="torso"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
  </joint>
  <link name="torso">
    <visual>
      <origin xyz="0 0 0.23" rpy="0 0 0"/>
      <geometry><box size="0.2 0.32 0.46"/></geometry>
      <material name="body_blue"/>
    </visual>
  </link>

  <!-- head: pan about z (positive turns to the robot's left), then tilt about y (positive looks down). -->
  <joint name="head_pan" type="revolute">
    <parent link="torso"/>
    <child link="neck"/>
    <origin xyz="0 0 0.46" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.4" upper="1.4" effort="5" velocity="2.0"/>
  </joint>
  <link name="neck">
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.08"/></geometry>
      <material name="joint_grey"/>
    </visual>
  </link>
  <joint name="head_tilt" type="revolute">
    <parent link="neck"/>
    <child link="head"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="0.7" effort="5" velocity="2.0"/>
  </joint>
  <link name="head">
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.18 0.16 0.2"/></geometry>
      <material name="skin"/>
    </visual>
  </link>
  <!-- a marker of where the head looks: two eyes on the front face. -->
  <joint name="eyes_fixed" type="fixed">
    <parent link="head"/>
    <child link="eyes"/>
    <origin xyz="0.09 0 0.13" rpy="0 0 0"/>
  </joint>
  <link name="eyes">
    <visual>
      <origin xyz="0 0.04 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.018" length="0.01"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 -0.04 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.018" length="0.01"/></geometry>
      <material name="dark"/>
    </visual>
  </link>

  <!-- right arm: shoulder pitch (forward raise) -> shoulder roll (abduction) -> elbow (flexion).
       Positive angles mean the same motion on both sides: forward, outward, bent. -->
  <joint name="right_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="right_shoulder_link"/>
    <origin xyz="0 -0.19 0.42" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.8" upper="2.6" effort="20" velocity="2.5"/>
  </joint>
  <link name="right_shoulder_link">
    <visual>
      <geometry><sphere radius="0.055"/></geometry>
      <material name="joint_grey"/>
    </visual>
  </link>
  <joint name="right_shoulder_roll" type="revolute">
    <parent link="right_shoulder_link"/>
    <child link="right_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.2" upper="1.6" effort="20" velocity="2.5"/>
  </joint>
  <link name="right_upper_arm">
    <visual>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.28"/></geometry>
      <material name="body_blue"/>
    </visual>
  </link>
  <joint name="right_elbow" type="revolute">
    <parent link="right_upper_arm"/>
    <child link="right_forearm"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="2.3" effort="10" velocity="3.0"/>
  </joint>
  <link name="right_forearm">
    <visual>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <geometry><cylinder radius="0.033" length="0.24"/></geometry>
      <material name="body_blue"/>
    </visual>
  </link>
  <joint name="right_wrist_fixed" type="fixed">
    <parent link="right_forearm"/>
    <child link="right_hand"/>
    <origin xyz="0 0 -0.26" rpy="0 0 0"/>
  </joint>
  <link name="right_hand">
    <visual>
      <geometry><box size="0.05 0.03 0.08"/></geometry>
      <material name="skin"/>
    </visual>
  </link>

  <!-- left arm: shoulder pitch (forward raise) -> shoulder roll (abduction) -> elbow (flexion).
       Positive angles mean the same motion on both sides: forward, outward, bent. -->
  <joint name="left_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="left_shoulder_link"/>
    <origin xyz="0 0.19 0.42" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.8" upper="2.6" effort="20" velocity="2.5"/>
  </joint>
  <link name="left_shoulder_link">
    <visual>
      <geometry><sphere radius="0.055"/></geometry>
      <material name="joint_grey"/>
    </visual>
  </link>
  <joint name="left_shoulder_roll" type="revolute">
    <parent link="left_shoulder_link"/>
    <child link="left_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="1.6" effort="20" velocity="2.5"/>
  </joint>
  <link name="left_upper_arm">
    <visual>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.28"/></geometry>
      <material name="body_blue"/>
    </visual>
  </link>
  <joint name="left_elbow" type="revolute">
    <parent link="left_upper_arm"/>
    <child link="left_forearm"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="2.3" effort="10" velocity="3.0"/>
  </joint>
  <link name="left_forearm">
    <visual>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <geometry><cylinder radius="0.033" length="0.24"/></geometry>
      <material name="body_blue"/>
    </visual>
  </link>
  <joint name="left_wrist_fixed" type="fixed">
    <parent link="left_forearm"/>
    <child link="left_hand"/>
    <origin xyz="0 0 -0.26" rpy="0 0 0"/>
  </joint>
  <link name="left_hand">
    <visual>
      <geometry><box size="0.05 0.03 0.08"/></geometry>
      <material name="skin"/>
    </visual>
  </link>
</robot>
