<?xml version="1.0"?>
<robot name="boxy">
  <link name="base_link">
    <inertial><origin xyz="0 0 0"/><mass value="150"/><inertia ixx="6.6513" iyy="10.351" izz="13.94" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.175"/><geometry><box size="0.84 0.64 0.35"/></geometry><material name="base_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0 0 0.175"/><geometry><box size="0.84 0.64 0.35"/></geometry></collision>
  </link>
  <joint name="torso_joint" type="fixed"><parent link="base_link"/><child link="torso_link"/><origin xyz="0 0 0.35" rpy="0 0 0"/></joint>
  <link name="torso_link">
    <inertial><origin xyz="0 0 0"/><mass value="30"/><inertia ixx="1.6953" iyy="1.6312" izz="0.514" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.05 0 0.375"/><geometry><box size="0.3 0.34 0.75"/></geometry><material name="torso_link_m"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision><origin xyz="-0.05 0 0.375"/><geometry><box size="0.3 0.34 0.75"/></geometry></collision>
  </link>
  <joint name="l_shoulder_pan_joint" type="revolute"><parent link="torso_link"/><child link="l_shoulder_pan_link"/><origin xyz="0.18 0.22 0.7" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9671" upper="2.9671" effort="30" velocity="2"/></joint>
  <link name="l_shoulder_pan_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0010667" iyy="0.0019417" izz="0.0019417" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.025 0 0"/><geometry><box size="0.13 0.08 0.08"/></geometry><material name="l_shoulder_pan_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0.025 0 0"/><geometry><box size="0.13 0.08 0.08"/></geometry></collision>
  </link>
  <joint name="l_shoulder_lift_joint" type="revolute"><parent link="l_shoulder_pan_link"/><child link="l_shoulder_lift_link"/><origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0944" upper="2.0944" effort="30" velocity="2"/></joint>
  <link name="l_shoulder_lift_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0010667" iyy="0.0010667" izz="0.0010667" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.08 0.08 0.08"/></geometry><material name="l_shoulder_lift_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.08 0.08 0.08"/></geometry></collision>
  </link>
  <joint name="l_upper_arm_roll_joint" type="revolute"><parent link="l_shoulder_lift_link"/><child link="l_upper_arm_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-2.9671" upper="2.9671" effort="30" velocity="2"/></joint>
  <link name="l_upper_arm_roll_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.000864" iyy="0.0044653" izz="0.0044653" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.15 0 0"/><geometry><box size="0.22 0.072 0.072"/></geometry><material name="l_upper_arm_roll_link_m"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision><origin xyz="0.15 0 0"/><geometry><box size="0.22 0.072 0.072"/></geometry></collision>
  </link>
  <joint name="l_elbow_flex_joint" type="revolute"><parent link="l_upper_arm_roll_link"/><child link="l_elbow_flex_link"/><origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0944" upper="2.0944" effort="30" velocity="2"/></joint>
  <link name="l_elbow_flex_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.00068267" iyy="0.00068267" izz="0.00068267" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.064 0.064 0.064"/></geometry><material name="l_elbow_flex_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.064 0.064 0.064"/></geometry></collision>
  </link>
  <joint name="l_forearm_roll_joint" type="revolute"><parent link="l_elbow_flex_link"/><child link="l_forearm_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-2.9671" upper="2.9671" effort="30" velocity="2"/></joint>
  <link name="l_forearm_roll_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.00068267" iyy="0.0036747" izz="0.0036747" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.14 0 0"/><geometry><box size="0.2 0.064 0.064"/></geometry><material name="l_forearm_roll_link_m"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision><origin xyz="0.14 0 0"/><geometry><box size="0.2 0.064 0.064"/></geometry></collision>
  </link>
  <joint name="l_wrist_flex_joint" type="revolute"><parent link="l_forearm_roll_link"/><child link="l_wrist_flex_link"/><origin xyz="0.28 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0944" upper="2.0944" effort="30" velocity="2"/></joint>
  <link name="l_wrist_flex_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.000384" iyy="0.000384" izz="0.000384" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.048 0.048 0.048"/></geometry><material name="l_wrist_flex_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.048 0.048 0.048"/></geometry></collision>
  </link>
  <joint name="l_wrist_roll_joint" type="revolute"><parent link="l_wrist_flex_link"/><child link="l_wrist_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-2.9671" upper="2.9671" effort="30" velocity="2"/></joint>
  <link name="l_wrist_roll_link"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="l_palm_joint" type="fixed"><parent link="l_wrist_roll_link"/><child link="l_palm_link"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="l_palm_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/><inertia ixx="0.00037083" iyy="0.00028567" izz="0.00044817" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.033 0 0"/><geometry><box size="0.066 0.08 0.05"/></geometry><material name="l_palm_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0.033 0 0"/><geometry><box size="0.066 0.08 0.05"/></geometry></collision>
  </link>
  <joint name="l_gripper_l_finger_joint" type="prismatic"><parent link="l_palm_link"/><child link="l_gripper_l_finger_link"/><origin xyz="0.066 0.005 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.05" effort="20" velocity="0.2"/></joint>
  <link name="l_gripper_l_finger_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.1"/><inertia ixx="6.0417e-06" iyy="3.9342e-05" izz="3.4967e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.032 0.005 0"/><geometry><box size="0.064 0.01 0.025"/></geometry><material name="l_gripper_l_finger_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0.032 0.005 0"/><geometry><box size="0.064 0.01 0.025"/></geometry></collision>
  </link>
  <joint name="l_gripper_r_finger_joint" type="prismatic"><parent link="l_palm_link"/><child link="l_gripper_r_finger_link"/><origin xyz="0.066 -0.005 0" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.05" effort="20" velocity="0.2"/></joint>
  <link name="l_gripper_r_finger_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.1"/><inertia ixx="6.0417e-06" iyy="3.9342e-05" izz="3.4967e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.032 -0.005 0"/><geometry><box size="0.064 0.01 0.025"/></geometry><material name="l_gripper_r_finger_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0.032 -0.005 0"/><geometry><box size="0.064 0.01 0.025"/></geometry></collision>
  </link>
  <joint name="l_tool_joint" type="fixed"><parent link="l_palm_link"/><child link="l_tool_frame"/><origin xyz="0.12 0 0" rpy="0 0 0"/></joint>
  <link name="l_tool_frame"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="r_shoulder_pan_joint" type="revolute"><parent link="torso_link"/><child link="r_shoulder_pan_link"/><origin xyz="0.18 -0.22 0.7" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9671" upper="2.9671" effort="30" velocity="2"/></joint>
  <link name="r_shoulder_pan_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0010667" iyy="0.0019417" izz="0.0019417" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.025 0 0"/><geometry><box size="0.13 0.08 0.08"/></geometry><material name="r_shoulder_pan_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0.025 0 0"/><geometry><box size="0.13 0.08 0.08"/></geometry></collision>
  </link>
  <joint name="r_shoulder_lift_joint" type="revolute"><parent link="r_shoulder_pan_link"/><child link="r_shoulder_lift_link"/><origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0944" upper="2.0944" effort="30" velocity="2"/></joint>
  <link name="r_shoulder_lift_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0010667" iyy="0.0010667" izz="0.0010667" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.08 0.08 0.08"/></geometry><material name="r_shoulder_lift_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.08 0.08 0.08"/></geometry></collision>
  </link>
  <joint name="r_upper_arm_roll_joint" type="revolute"><parent link="r_shoulder_lift_link"/><child link="r_upper_arm_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-2.9671" upper="2.9671" effort="30" velocity="2"/></joint>
  <link name="r_upper_arm_roll_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.000864" iyy="0.0044653" izz="0.0044653" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.15 0 0"/><geometry><box size="0.22 0.072 0.072"/></geometry><material name="r_upper_arm_roll_link_m"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision><origin xyz="0.15 0 0"/><geometry><box size="0.22 0.072 0.072"/></geometry></collision>
  </link>
  <joint name="r_elbow_flex_joint" type="revolute"><parent link="r_upper_arm_roll_link"/><child link="r_elbow_flex_link"/><origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0944" upper="2.0944" effort="30" velocity="2"/></joint>
  <link name="r_elbow_flex_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.00068267" iyy="0.00068267" izz="0.00068267" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.064 0.064 0.064"/></geometry><material name="r_elbow_flex_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.064 0.064 0.064"/></geometry></collision>
  </link>
  <joint name="r_forearm_roll_joint" type="revolute"><parent link="r_elbow_flex_link"/><child link="r_forearm_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-2.9671" upper="2.9671" effort="30" velocity="2"/></joint>
  <link name="r_forearm_roll_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.00068267" iyy="0.0036747" izz="0.0036747" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.14 0 0"/><geometry><box size="0.2 0.064 0.064"/></geometry><material name="r_forearm_roll_link_m"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision><origin xyz="0.14 0 0"/><geometry><box size="0.2 0.064 0.064"/></geometry></collision>
  </link>
  <joint name="r_wrist_flex_joint" type="revolute"><parent link="r_forearm_roll_link"/><child link="r_wrist_flex_link"/><origin xyz="0.28 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0944" upper="2.0944" effort="30" velocity="2"/></joint>
  <link name="r_wrist_flex_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.000384" iyy="0.000384" izz="0.000384" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.048 0.048 0.048"/></geometry><material name="r_wrist_flex_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.048 0.048 0.048"/></geometry></collision>
  </link>
  <joint name="r_wrist_roll_joint" type="revolute"><parent link="r_wrist_flex_link"/><child link="r_wrist_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-2.9671" upper="2.9671" effort="30" velocity="2"/></joint>
  <link name="r_wrist_roll_link"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="r_palm_joint" type="fixed"><parent link="r_wrist_roll_link"/><child link="r_palm_link"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="r_palm_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/><inertia ixx="0.00037083" iyy="0.00028567" izz="0.00044817" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.033 0 0"/><geometry><box size="0.066 0.08 0.05"/></geometry><material name="r_palm_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0.033 0 0"/><geometry><box size="0.066 0.08 0.05"/></geometry></collision>
  </link>
  <joint name="r_gripper_l_finger_joint" type="prismatic"><parent link="r_palm_link"/><child link="r_gripper_l_finger_link"/><origin xyz="0.066 0.005 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.05" effort="20" velocity="0.2"/></joint>
  <link name="r_gripper_l_finger_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.1"/><inertia ixx="6.0417e-06" iyy="3.9342e-05" izz="3.4967e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.032 0.005 0"/><geometry><box size="0.064 0.01 0.025"/></geometry><material name="r_gripper_l_finger_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0.032 0.005 0"/><geometry><box size="0.064 0.01 0.025"/></geometry></collision>
  </link>
  <joint name="r_gripper_r_finger_joint" type="prismatic"><parent link="r_palm_link"/><child link="r_gripper_r_finger_link"/><origin xyz="0.066 -0.005 0" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.05" effort="20" velocity="0.2"/></joint>
  <link name="r_gripper_r_finger_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.1"/><inertia ixx="6.0417e-06" iyy="3.9342e-05" izz="3.4967e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.032 -0.005 0"/><geometry><box size="0.064 0.01 0.025"/></geometry><material name="r_gripper_r_finger_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0.032 -0.005 0"/><geometry><box size="0.064 0.01 0.025"/></geometry></collision>
  </link>
  <joint name="r_tool_joint" type="fixed"><parent link="r_palm_link"/><child link="r_tool_frame"/><origin xyz="0.12 0 0" rpy="0 0 0"/></joint>
  <link name="r_tool_frame"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="mast_joint" type="fixed"><parent link="base_link"/><child link="mast_link"/><origin xyz="-0.3 0 0.35" rpy="0 0 0"/></joint>
  <link name="mast_link">
    <inertial><origin xyz="0 0 0"/><mass value="2"/><inertia ixx="0.18417" iyy="0.18417" izz="0.00083333" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.525"/><geometry><box size="0.05 0.05 1.05"/></geometry><material name="mast_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0.525"/><geometry><box size="0.05 0.05 1.05"/></geometry></collision>
  </link>
  <joint name="head_pan_joint" type="revolute"><parent link="mast_link"/><child link="head_pan_link"/><origin xyz="0 0 1.05" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.5708" upper="1.5708" effort="10" velocity="3"/></joint>
  <link name="head_pan_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/><inertia ixx="0.00041667" iyy="0.00041667" izz="0.00053333" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.08 0.08 0.06"/></geometry><material name="head_pan_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
  </link>
  <joint name="head_tilt_joint" type="revolute"><parent link="head_pan_link"/><child link="head_tilt_link"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.5" upper="1.3" effort="10" velocity="3"/></joint>
  <link name="head_tilt_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/><inertia ixx="0.0030833" iyy="0.00086667" izz="0.0034167" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.03 0 0.03"/><geometry><box size="0.12 0.26 0.08"/></geometry><material name="head_tilt_link_m"><color rgba="0.2 0.35 0.7 1"/></material></visual>
  </link>
  <joint name="camera_joint" type="fixed"><parent link="head_tilt_link"/><child link="camera"/><origin xyz="0.08 0 0.05" rpy="0 0 0"/></joint>
  <link name="camera"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>
