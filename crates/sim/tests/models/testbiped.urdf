<?xml version="1.0"?>
<!-- A small biped for tfswalk's tests of `robot init`: written as a URDF export is (no floor,
     no floating base, no actuators); the right leg's pitch axes point along -Y. -->
<robot name="testbiped">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.08"/><mass value="1.0"/><inertia ixx="0.003767" iyy="0.002667" izz="0.002167" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.08"/><geometry><box size="0.08 0.14 0.16"/></geometry><material name="grey"><color rgba="0.7 0.7 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 0.08"/><geometry><box size="0.08 0.14 0.16"/></geometry></collision>
  </link>
  <link name="head">
    <inertial><origin xyz="0 0 0.03"/><mass value="0.15"/><inertia ixx="0.000090" iyy="0.000090" izz="0.000090" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.03"/><geometry><box size="0.06 0.06 0.06"/></geometry><material name="grey"><color rgba="0.7 0.7 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 0.03"/><geometry><box size="0.06 0.06 0.06"/></geometry></collision>
  </link>
  <joint name="neck" type="fixed"><parent link="base_link"/><child link="head"/><origin xyz="0 0 0.16"/></joint>
  <link name="l_hip_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="0.000008" iyy="0.000008" izz="0.000008" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.03 0.03 0.03"/></geometry><material name="grey"><color rgba="0.7 0.7 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.03 0.03 0.03"/></geometry></collision>
  </link>
  <joint name="l_hip_roll_joint" type="revolute">
    <parent link="base_link"/><child link="l_hip_link"/>
    <origin xyz="0 0.045 -0.01"/><axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="4" velocity="6"/>
  </joint>
  <link name="l_thigh">
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.3"/><inertia ixx="0.000400" iyy="0.000400" izz="0.000080" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.06"/><geometry><box size="0.04 0.04 0.12"/></geometry><material name="grey"><color rgba="0.7 0.7 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 -0.06"/><geometry><box size="0.04 0.04 0.12"/></geometry></collision>
  </link>
  <joint name="l_hip_pitch_joint" type="revolute">
    <parent link="l_hip_link"/><child link="l_thigh"/>
    <origin xyz="0 0 -0.02"/><axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="0.6" effort="4" velocity="6"/>
  </joint>
  <link name="l_shank">
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.25"/><inertia ixx="0.000333" iyy="0.000333" izz="0.000067" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.06"/><geometry><box size="0.04 0.04 0.12"/></geometry><material name="grey"><color rgba="0.7 0.7 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 -0.06"/><geometry><box size="0.04 0.04 0.12"/></geometry></collision>
  </link>
  <joint name="l_knee_joint" type="revolute">
    <parent link="l_thigh"/><child link="l_shank"/>
    <origin xyz="0 0 -0.12"/><axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="2.0" effort="4" velocity="6"/>
  </joint>
  <link name="l_ankle_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="0.000008" iyy="0.000008" izz="0.000008" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.03 0.03 0.03"/></geometry><material name="grey"><color rgba="0.7 0.7 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.03 0.03 0.03"/></geometry></collision>
  </link>
  <joint name="l_ankle_pitch_joint" type="revolute">
    <parent link="l_shank"/><child link="l_ankle_link"/>
    <origin xyz="0 0 -0.12"/><axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="4" velocity="6"/>
  </joint>
  <link name="l_foot">
    <inertial><origin xyz="0.01 0 -0.03"/><mass value="0.12"/><inertia ixx="0.000053" iyy="0.000148" izz="0.000193" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.01 0 -0.03"/><geometry><box size="0.12 0.07 0.02"/></geometry><material name="grey"><color rgba="0.8 0.3 0.3 1"/></material></visual>
    <collision><origin xyz="0.01 0 -0.03"/><geometry><box size="0.12 0.07 0.02"/></geometry></collision>
  </link>
  <joint name="l_ankle_roll_joint" type="revolute">
    <parent link="l_ankle_link"/><child link="l_foot"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="4" velocity="6"/>
  </joint>
  <link name="l_upper_arm">
    <inertial><origin xyz="0 0 -0.05"/><mass value="0.1"/><inertia ixx="0.000091" iyy="0.000091" izz="0.000015" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.05"/><geometry><box size="0.03 0.03 0.1"/></geometry><material name="grey"><color rgba="0.7 0.7 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 -0.05"/><geometry><box size="0.03 0.03 0.1"/></geometry></collision>
  </link>
  <joint name="l_shoulder_pitch_joint" type="revolute">
    <parent link="base_link"/><child link="l_upper_arm"/>
    <origin xyz="0 0.09 0.14"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="4" velocity="6"/>
  </joint>
  <link name="l_forearm">
    <inertial><origin xyz="0 0 -0.045"/><mass value="0.08"/><inertia ixx="0.000060" iyy="0.000060" izz="0.000012" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.045"/><geometry><box size="0.03 0.03 0.09"/></geometry><material name="grey"><color rgba="0.7 0.7 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 -0.045"/><geometry><box size="0.03 0.03 0.09"/></geometry></collision>
  </link>
  <joint name="l_elbow_joint" type="revolute">
    <parent link="l_upper_arm"/><child link="l_forearm"/>
    <origin xyz="0 0 -0.1"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="0.1" effort="4" velocity="6"/>
  </joint>
  <link name="r_hip_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="0.000008" iyy="0.000008" izz="0.000008" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.03 0.03 0.03"/></geometry><material name="grey"><color rgba="0.7 0.7 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.03 0.03 0.03"/></geometry></collision>
  </link>
  <joint name="r_hip_roll_joint" type="revolute">
    <parent link="base_link"/><child link="r_hip_link"/>
    <origin xyz="0 -0.045 -0.01"/><axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="4" velocity="6"/>
  </joint>
  <link name="r_thigh">
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.3"/><inertia ixx="0.000400" iyy="0.000400" izz="0.000080" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.06"/><geometry><box size="0.04 0.04 0.12"/></geometry><material name="grey"><color rgba="0.7 0.7 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 -0.06"/><geometry><box size="0.04 0.04 0.12"/></geometry></collision>
  </link>
  <joint name="r_hip_pitch_joint" type="revolute">
    <parent link="r_hip_link"/><child link="r_thigh"/>
    <origin xyz="0 0 -0.02"/><axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="1.6" effort="4" velocity="6"/>
  </joint>
  <link name="r_shank">
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.25"/><inertia ixx="0.000333" iyy="0.000333" izz="0.000067" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.06"/><geometry><box size="0.04 0.04 0.12"/></geometry><material name="grey"><color rgba="0.7 0.7 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 -0.06"/><geometry><box size="0.04 0.04 0.12"/></geometry></collision>
  </link>
  <joint name="r_knee_joint" type="revolute">
    <parent link="r_thigh"/><child link="r_shank"/>
    <origin xyz="0 0 -0.12"/><axis xyz="0 -1 0"/>
    <limit lower="-2.0" upper="0.1" effort="4" velocity="6"/>
  </joint>
  <link name="r_ankle_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="0.000008" iyy="0.000008" izz="0.000008" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.03 0.03 0.03"/></geometry><material name="grey"><color rgba="0.7 0.7 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.03 0.03 0.03"/></geometry></collision>
  </link>
  <joint name="r_ankle_pitch_joint" type="revolute">
    <parent link="r_shank"/><child link="r_ankle_link"/>
    <origin xyz="0 0 -0.12"/><axis xyz="0 -1 0"/>
    <limit lower="-1.2" upper="1.2" effort="4" velocity="6"/>
  </joint>
  <link name="r_foot">
    <inertial><origin xyz="0.01 0 -0.03"/><mass value="0.12"/><inertia ixx="0.000053" iyy="0.000148" izz="0.000193" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.01 0 -0.03"/><geometry><box size="0.12 0.07 0.02"/></geometry><material name="grey"><color rgba="0.8 0.3 0.3 1"/></material></visual>
    <collision><origin xyz="0.01 0 -0.03"/><geometry><box size="0.12 0.07 0.02"/></geometry></collision>
  </link>
  <joint name="r_ankle_roll_joint" type="revolute">
    <parent link="r_ankle_link"/><child link="r_foot"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="4" velocity="6"/>
  </joint>
  <link name="r_upper_arm">
    <inertial><origin xyz="0 0 -0.05"/><mass value="0.1"/><inertia ixx="0.000091" iyy="0.000091" izz="0.000015" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.05"/><geometry><box size="0.03 0.03 0.1"/></geometry><material name="grey"><color rgba="0.7 0.7 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 -0.05"/><geometry><box size="0.03 0.03 0.1"/></geometry></collision>
  </link>
  <joint name="r_shoulder_pitch_joint" type="revolute">
    <parent link="base_link"/><child link="r_upper_arm"/>
    <origin xyz="0 -0.09 0.14"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="4" velocity="6"/>
  </joint>
  <link name="r_forearm">
    <inertial><origin xyz="0 0 -0.045"/><mass value="0.08"/><inertia ixx="0.000060" iyy="0.000060" izz="0.000012" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.045"/><geometry><box size="0.03 0.03 0.09"/></geometry><material name="grey"><color rgba="0.7 0.7 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 -0.045"/><geometry><box size="0.03 0.03 0.09"/></geometry></collision>
  </link>
  <joint name="r_elbow_joint" type="revolute">
    <parent link="r_upper_arm"/><child link="r_forearm"/>
    <origin xyz="0 0 -0.1"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="0.1" effort="4" velocity="6"/>
  </joint>
</robot>
