<?xml version="1.0"?>
<robot name="humanoid">
  <link name="pelvis">
    <inertial><origin xyz="0 0 0"/><mass value="10"/><inertia ixx="0.083333" iyy="0.041667" izz="0.10833" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.3 0.1"/></geometry><material name="pelvis_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.3 0.1"/></geometry></collision>
  </link>
  <joint name="torso_joint" type="fixed"><parent link="pelvis"/><child link="torso"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="torso">
    <inertial><origin xyz="0 0 0"/><mass value="20"/><inertia ixx="0.53017" iyy="0.40417" izz="0.25933" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.245"/><geometry><box size="0.2 0.34 0.45"/></geometry><material name="torso_m"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision><origin xyz="0 0 0.245"/><geometry><box size="0.2 0.34 0.45"/></geometry></collision>
  </link>
  <joint name="neck_yaw" type="revolute"><parent link="torso"/><child link="neck"/><origin xyz="0 0 0.45" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.2" upper="1.2" effort="20" velocity="2"/></joint>
  <link name="neck">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/><inertia ixx="0.00041667" iyy="0.00041667" izz="0.0003" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.04"/><geometry><box size="0.06 0.06 0.08"/></geometry><material name="neck_m"><color rgba="0.85 0.7 0.6 1"/></material></visual>
  </link>
  <joint name="head_pitch" type="revolute"><parent link="neck"/><child link="head"/><origin xyz="0 0 0.08" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.3" upper="1" effort="20" velocity="2"/></joint>
  <link name="head">
    <inertial><origin xyz="0 0 0"/><mass value="3"/><inertia ixx="0.015625" iyy="0.017225" izz="0.01285" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.01 0 0.1"/><geometry><box size="0.17 0.15 0.2"/></geometry><material name="head_m"><color rgba="0.85 0.7 0.6 1"/></material></visual>
  </link>
  <joint name="clavicle_l" type="revolute"><parent link="torso"/><child link="shoulder_l"/><origin xyz="0 0.1 0.42" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.35" upper="0.35" effort="300" velocity="3"/></joint>
  <link name="shoulder_l">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0010271" iyy="0.00070417" izz="0.0010271" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0.045 0"/><geometry><box size="0.065 0.09 0.065"/></geometry><material name="shoulder_l_m"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision><origin xyz="0 0.045 0"/><geometry><box size="0.065 0.09 0.065"/></geometry></collision>
  </link>
  <joint name="shoulder_pitch_l" type="revolute"><parent link="shoulder_l"/><child link="shoulder_pitch_l"/><origin xyz="0 0.09 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.8" upper="1.2" effort="300" velocity="3"/></joint>
  <link name="shoulder_pitch_l"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder_roll_l" type="revolute"><parent link="shoulder_pitch_l"/><child link="shoulder_roll_l"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.4" upper="2.4" effort="300" velocity="3"/></joint>
  <link name="shoulder_roll_l"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder_yaw_l" type="revolute"><parent link="shoulder_roll_l"/><child link="upperarm_l"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.6" upper="1.6" effort="300" velocity="3"/></joint>
  <link name="upperarm_l">
    <inertial><origin xyz="0 0 0"/><mass value="1.5"/><inertia ixx="0.010328" iyy="0.010328" izz="0.0010563" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.15"/><geometry><box size="0.065 0.065 0.28"/></geometry><material name="upperarm_l_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 -0.15"/><geometry><box size="0.065 0.065 0.28"/></geometry></collision>
  </link>
  <joint name="elbow_l" type="revolute"><parent link="upperarm_l"/><child link="elbow_l"/><origin xyz="0 0 -0.3" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="0" effort="300" velocity="3"/></joint>
  <link name="elbow_l">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0058877" iyy="0.0058877" izz="0.00050876" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.14"/><geometry><box size="0.05525 0.05525 0.26"/></geometry><material name="elbow_l_m"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision><origin xyz="0 0 -0.14"/><geometry><box size="0.05525 0.05525 0.26"/></geometry></collision>
  </link>
  <joint name="wrist_roll_l" type="revolute"><parent link="elbow_l"/><child link="wrist_roll_l"/><origin xyz="0 0 -0.28" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.6" upper="1.6" effort="300" velocity="3"/></joint>
  <link name="wrist_roll_l"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="wrist_pitch_l" type="revolute"><parent link="wrist_roll_l"/><child link="wrist_pitch_l"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.8" upper="1.8" effort="300" velocity="3"/></joint>
  <link name="wrist_pitch_l"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="wrist_yaw_l" type="revolute"><parent link="wrist_pitch_l"/><child link="wrist_l"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.6" upper="0.6" effort="300" velocity="3"/></joint>
  <link name="wrist_l">
    <inertial><origin xyz="0 0 0"/><mass value="0.4"/><inertia ixx="0.00032417" iyy="0.00035333" izz="0.00051083" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.035"/><geometry><box size="0.09 0.085 0.05"/></geometry><material name="wrist_l_m"><color rgba="0.85 0.7 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 -0.035"/><geometry><box size="0.09 0.085 0.05"/></geometry></collision>
  </link>
  <joint name="thumb_joint_l" type="revolute"><parent link="wrist_l"/><child link="thumb_l"/><origin xyz="-0.042 0 -0.06" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-0.5" upper="0.35" effort="1.5" velocity="2.5"/></joint>
  <link name="thumb_l">
    <inertial><origin xyz="0 0 0"/><mass value="0.03"/><inertia ixx="1.4785e-05" iyy="1.4703e-05" izz="1.3625e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry><material name="thumb_l_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry></collision>
  </link>
  <joint name="index_joint_l" type="revolute"><parent link="wrist_l"/><child link="index_l"/><origin xyz="0.042 -0.027 -0.06" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.5" upper="0.35" effort="1.5" velocity="2.5"/></joint>
  <link name="index_l">
    <inertial><origin xyz="0 0 0"/><mass value="0.03"/><inertia ixx="1.4785e-05" iyy="1.4703e-05" izz="1.3625e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry><material name="index_l_m"><color rgba="0.85 0.7 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry></collision>
  </link>
  <joint name="middle_joint_l" type="revolute"><parent link="wrist_l"/><child link="middle_l"/><origin xyz="0.042 -0.009 -0.06" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.5" upper="0.35" effort="1.5" velocity="2.5"/></joint>
  <link name="middle_l">
    <inertial><origin xyz="0 0 0"/><mass value="0.03"/><inertia ixx="1.4785e-05" iyy="1.4703e-05" izz="1.3625e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry><material name="middle_l_m"><color rgba="0.85 0.7 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry></collision>
  </link>
  <joint name="ring_joint_l" type="revolute"><parent link="wrist_l"/><child link="ring_l"/><origin xyz="0.042 0.009 -0.06" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.5" upper="0.35" effort="1.5" velocity="2.5"/></joint>
  <link name="ring_l">
    <inertial><origin xyz="0 0 0"/><mass value="0.03"/><inertia ixx="1.4785e-05" iyy="1.4703e-05" izz="1.3625e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry><material name="ring_l_m"><color rgba="0.85 0.7 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry></collision>
  </link>
  <joint name="pinky_joint_l" type="revolute"><parent link="wrist_l"/><child link="pinky_l"/><origin xyz="0.042 0.027 -0.06" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.5" upper="0.35" effort="1.5" velocity="2.5"/></joint>
  <link name="pinky_l">
    <inertial><origin xyz="0 0 0"/><mass value="0.03"/><inertia ixx="1.4785e-05" iyy="1.4703e-05" izz="1.3625e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry><material name="pinky_l_m"><color rgba="0.85 0.7 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry></collision>
  </link>
  <joint name="grasp_joint_l" type="fixed"><parent link="wrist_l"/><child link="grasp_l"/><origin xyz="0 0 -0.1" rpy="0 0 0"/></joint>
  <link name="grasp_l"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="clavicle_r" type="revolute"><parent link="torso"/><child link="shoulder_r"/><origin xyz="0 -0.1 0.42" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.35" upper="0.35" effort="300" velocity="3"/></joint>
  <link name="shoulder_r">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0010271" iyy="0.00070417" izz="0.0010271" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 -0.045 0"/><geometry><box size="0.065 0.09 0.065"/></geometry><material name="shoulder_r_m"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision><origin xyz="0 -0.045 0"/><geometry><box size="0.065 0.09 0.065"/></geometry></collision>
  </link>
  <joint name="shoulder_pitch_r" type="revolute"><parent link="shoulder_r"/><child link="shoulder_pitch_r"/><origin xyz="0 -0.09 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.8" upper="1.2" effort="300" velocity="3"/></joint>
  <link name="shoulder_pitch_r"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder_roll_r" type="revolute"><parent link="shoulder_pitch_r"/><child link="shoulder_roll_r"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-2.4" upper="0.4" effort="300" velocity="3"/></joint>
  <link name="shoulder_roll_r"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder_yaw_r" type="revolute"><parent link="shoulder_roll_r"/><child link="upperarm_r"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.6" upper="1.6" effort="300" velocity="3"/></joint>
  <link name="upperarm_r">
    <inertial><origin xyz="0 0 0"/><mass value="1.5"/><inertia ixx="0.010328" iyy="0.010328" izz="0.0010563" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.15"/><geometry><box size="0.065 0.065 0.28"/></geometry><material name="upperarm_r_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 -0.15"/><geometry><box size="0.065 0.065 0.28"/></geometry></collision>
  </link>
  <joint name="elbow_r" type="revolute"><parent link="upperarm_r"/><child link="elbow_r"/><origin xyz="0 0 -0.3" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="0" effort="300" velocity="3"/></joint>
  <link name="elbow_r">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0058877" iyy="0.0058877" izz="0.00050876" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.14"/><geometry><box size="0.05525 0.05525 0.26"/></geometry><material name="elbow_r_m"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision><origin xyz="0 0 -0.14"/><geometry><box size="0.05525 0.05525 0.26"/></geometry></collision>
  </link>
  <joint name="wrist_roll_r" type="revolute"><parent link="elbow_r"/><child link="wrist_roll_r"/><origin xyz="0 0 -0.28" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.6" upper="1.6" effort="300" velocity="3"/></joint>
  <link name="wrist_roll_r"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="wrist_pitch_r" type="revolute"><parent link="wrist_roll_r"/><child link="wrist_pitch_r"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.8" upper="1.8" effort="300" velocity="3"/></joint>
  <link name="wrist_pitch_r"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="wrist_yaw_r" type="revolute"><parent link="wrist_pitch_r"/><child link="wrist_r"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.6" upper="0.6" effort="300" velocity="3"/></joint>
  <link name="wrist_r">
    <inertial><origin xyz="0 0 0"/><mass value="0.4"/><inertia ixx="0.00032417" iyy="0.00035333" izz="0.00051083" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.035"/><geometry><box size="0.09 0.085 0.05"/></geometry><material name="wrist_r_m"><color rgba="0.85 0.7 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 -0.035"/><geometry><box size="0.09 0.085 0.05"/></geometry></collision>
  </link>
  <joint name="thumb_joint_r" type="revolute"><parent link="wrist_r"/><child link="thumb_r"/><origin xyz="-0.042 0 -0.06" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-0.5" upper="0.35" effort="1.5" velocity="2.5"/></joint>
  <link name="thumb_r">
    <inertial><origin xyz="0 0 0"/><mass value="0.03"/><inertia ixx="1.4785e-05" iyy="1.4703e-05" izz="1.3625e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry><material name="thumb_r_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry></collision>
  </link>
  <joint name="index_joint_r" type="revolute"><parent link="wrist_r"/><child link="index_r"/><origin xyz="0.042 -0.027 -0.06" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.5" upper="0.35" effort="1.5" velocity="2.5"/></joint>
  <link name="index_r">
    <inertial><origin xyz="0 0 0"/><mass value="0.03"/><inertia ixx="1.4785e-05" iyy="1.4703e-05" izz="1.3625e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry><material name="index_r_m"><color rgba="0.85 0.7 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry></collision>
  </link>
  <joint name="middle_joint_r" type="revolute"><parent link="wrist_r"/><child link="middle_r"/><origin xyz="0.042 -0.009 -0.06" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.5" upper="0.35" effort="1.5" velocity="2.5"/></joint>
  <link name="middle_r">
    <inertial><origin xyz="0 0 0"/><mass value="0.03"/><inertia ixx="1.4785e-05" iyy="1.4703e-05" izz="1.3625e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry><material name="middle_r_m"><color rgba="0.85 0.7 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry></collision>
  </link>
  <joint name="ring_joint_r" type="revolute"><parent link="wrist_r"/><child link="ring_r"/><origin xyz="0.042 0.009 -0.06" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.5" upper="0.35" effort="1.5" velocity="2.5"/></joint>
  <link name="ring_r">
    <inertial><origin xyz="0 0 0"/><mass value="0.03"/><inertia ixx="1.4785e-05" iyy="1.4703e-05" izz="1.3625e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry><material name="ring_r_m"><color rgba="0.85 0.7 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry></collision>
  </link>
  <joint name="pinky_joint_r" type="revolute"><parent link="wrist_r"/><child link="pinky_r"/><origin xyz="0.042 0.027 -0.06" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.5" upper="0.35" effort="1.5" velocity="2.5"/></joint>
  <link name="pinky_r">
    <inertial><origin xyz="0 0 0"/><mass value="0.03"/><inertia ixx="1.4785e-05" iyy="1.4703e-05" izz="1.3625e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry><material name="pinky_r_m"><color rgba="0.85 0.7 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 -0.0375"/><geometry><box size="0.016 0.017 0.075"/></geometry></collision>
  </link>
  <joint name="grasp_joint_r" type="fixed"><parent link="wrist_r"/><child link="grasp_r"/><origin xyz="0 0 -0.1" rpy="0 0 0"/></joint>
  <link name="grasp_r"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>
