<?xml version="1.0"?>
<robot name="pr2">
  <link name="base_link">
    <inertial><origin xyz="0 0 0"/><mass value="100"/><inertia ixx="4.38" iyy="4.38" izz="7.26" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.15"/><geometry><box size="0.66 0.66 0.3"/></geometry><material name="base_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0 0 0.15"/><geometry><box size="0.66 0.66 0.3"/></geometry></collision>
  </link>
  <joint name="torso_lift_joint" type="prismatic"><parent link="base_link"/><child link="torso_lift_link"/><origin xyz="-0.05 0 0.8" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="0" upper="0.3" effort="1000" velocity="0.1"/></joint>
  <link name="torso_lift_link">
    <inertial><origin xyz="0 0 0"/><mass value="10"/><inertia ixx="0.32708" iyy="0.31742" izz="0.14033" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.05 0 -0.17"/><geometry><box size="0.28 0.3 0.55"/></geometry><material name="torso_lift_link_m"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision><origin xyz="-0.05 0 -0.17"/><geometry><box size="0.28 0.3 0.55"/></geometry></collision>
  </link>
  <joint name="l_shoulder_pan_joint" type="revolute"><parent link="torso_lift_link"/><child link="l_shoulder_pan_link"/><origin xyz="0 0.188 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.7146" upper="2.2854" effort="30" velocity="2"/></joint>
  <link name="l_shoulder_pan_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0016667" iyy="0.0041667" izz="0.0041667" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.05 0 0"/><geometry><box size="0.2 0.1 0.1"/></geometry><material name="l_shoulder_pan_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0.05 0 0"/><geometry><box size="0.2 0.1 0.1"/></geometry></collision>
  </link>
  <joint name="l_shoulder_lift_joint" type="revolute"><parent link="l_shoulder_pan_link"/><child link="l_shoulder_lift_link"/><origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.5236" upper="1.3963" effort="30" velocity="2"/></joint>
  <link name="l_shoulder_lift_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0016667" iyy="0.0016667" izz="0.0016667" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.1 0.1 0.1"/></geometry><material name="l_shoulder_lift_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <joint name="l_upper_arm_roll_joint" type="revolute"><parent link="l_shoulder_lift_link"/><child link="l_upper_arm_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.65" upper="3.75" effort="30" velocity="2"/></joint>
  <link name="l_upper_arm_roll_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.00135" iyy="0.008175" izz="0.008175" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.2 0 0"/><geometry><box size="0.3 0.09 0.09"/></geometry><material name="l_upper_arm_roll_link_m"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision><origin xyz="0.2 0 0"/><geometry><box size="0.3 0.09 0.09"/></geometry></collision>
  </link>
  <joint name="l_elbow_flex_joint" type="revolute"><parent link="l_upper_arm_roll_link"/><child link="l_elbow_flex_link"/><origin xyz="0.4 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.3213" upper="0" effort="30" velocity="2"/></joint>
  <link name="l_elbow_flex_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0010667" iyy="0.0010667" izz="0.0010667" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.08 0.08 0.08"/></geometry><material name="l_elbow_flex_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.08 0.08 0.08"/></geometry></collision>
  </link>
  <joint name="l_forearm_roll_joint" type="revolute"><parent link="l_elbow_flex_link"/><child link="l_forearm_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3.1416" upper="3.1416" effort="30" velocity="2"/></joint>
  <link name="l_forearm_roll_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0010667" iyy="0.0046034" izz="0.0046034" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.1605 0 0"/><geometry><box size="0.221 0.08 0.08"/></geometry><material name="l_forearm_roll_link_m"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision><origin xyz="0.1605 0 0"/><geometry><box size="0.221 0.08 0.08"/></geometry></collision>
  </link>
  <joint name="l_wrist_flex_joint" type="revolute"><parent link="l_forearm_roll_link"/><child link="l_wrist_flex_link"/><origin xyz="0.321 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.094" upper="0" effort="30" velocity="2"/></joint>
  <link name="l_wrist_flex_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0006" iyy="0.0006" izz="0.0006" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.06 0.06 0.06"/></geometry><material name="l_wrist_flex_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.06 0.06 0.06"/></geometry></collision>
  </link>
  <joint name="l_wrist_roll_joint" type="revolute"><parent link="l_wrist_flex_link"/><child link="l_wrist_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3.1416" upper="3.1416" effort="30" velocity="2"/></joint>
  <link name="l_wrist_roll_link"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="l_palm_joint" type="fixed"><parent link="l_wrist_roll_link"/><child link="l_palm_link"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="l_palm_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/><inertia ixx="0.00037083" iyy="0.00051254" izz="0.00067504" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.0495 0 0"/><geometry><box size="0.099 0.08 0.05"/></geometry><material name="l_palm_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0.0495 0 0"/><geometry><box size="0.099 0.08 0.05"/></geometry></collision>
  </link>
  <joint name="l_gripper_l_finger_joint" type="prismatic"><parent link="l_palm_link"/><child link="l_gripper_l_finger_link"/><origin xyz="0.099 0.005 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.045" effort="20" velocity="0.2"/></joint>
  <link name="l_gripper_l_finger_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.1"/><inertia ixx="6.0417e-06" iyy="7.4217e-05" izz="6.9842e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.0455 0.005 0"/><geometry><box size="0.091 0.01 0.025"/></geometry><material name="l_gripper_l_finger_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0.0455 0.005 0"/><geometry><box size="0.091 0.01 0.025"/></geometry></collision>
  </link>
  <joint name="l_gripper_r_finger_joint" type="prismatic"><parent link="l_palm_link"/><child link="l_gripper_r_finger_link"/><origin xyz="0.099 -0.005 0" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.045" effort="20" velocity="0.2"/></joint>
  <link name="l_gripper_r_finger_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.1"/><inertia ixx="6.0417e-06" iyy="7.4217e-05" izz="6.9842e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.0455 -0.005 0"/><geometry><box size="0.091 0.01 0.025"/></geometry><material name="l_gripper_r_finger_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0.0455 -0.005 0"/><geometry><box size="0.091 0.01 0.025"/></geometry></collision>
  </link>
  <joint name="l_tool_joint" type="fixed"><parent link="l_palm_link"/><child link="l_tool_frame"/><origin xyz="0.18 0 0" rpy="0 0 0"/></joint>
  <link name="l_tool_frame"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="r_shoulder_pan_joint" type="revolute"><parent link="torso_lift_link"/><child link="r_shoulder_pan_link"/><origin xyz="0 -0.188 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.2854" upper="0.7146" effort="30" velocity="2"/></joint>
  <link name="r_shoulder_pan_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0016667" iyy="0.0041667" izz="0.0041667" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.05 0 0"/><geometry><box size="0.2 0.1 0.1"/></geometry><material name="r_shoulder_pan_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0.05 0 0"/><geometry><box size="0.2 0.1 0.1"/></geometry></collision>
  </link>
  <joint name="r_shoulder_lift_joint" type="revolute"><parent link="r_shoulder_pan_link"/><child link="r_shoulder_lift_link"/><origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.5236" upper="1.3963" effort="30" velocity="2"/></joint>
  <link name="r_shoulder_lift_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0016667" iyy="0.0016667" izz="0.0016667" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.1 0.1 0.1"/></geometry><material name="r_shoulder_lift_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <joint name="r_upper_arm_roll_joint" type="revolute"><parent link="r_shoulder_lift_link"/><child link="r_upper_arm_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3.75" upper="0.65" effort="30" velocity="2"/></joint>
  <link name="r_upper_arm_roll_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.00135" iyy="0.008175" izz="0.008175" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.2 0 0"/><geometry><box size="0.3 0.09 0.09"/></geometry><material name="r_upper_arm_roll_link_m"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision><origin xyz="0.2 0 0"/><geometry><box size="0.3 0.09 0.09"/></geometry></collision>
  </link>
  <joint name="r_elbow_flex_joint" type="revolute"><parent link="r_upper_arm_roll_link"/><child link="r_elbow_flex_link"/><origin xyz="0.4 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.3213" upper="0" effort="30" velocity="2"/></joint>
  <link name="r_elbow_flex_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0010667" iyy="0.0010667" izz="0.0010667" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.08 0.08 0.08"/></geometry><material name="r_elbow_flex_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.08 0.08 0.08"/></geometry></collision>
  </link>
  <joint name="r_forearm_roll_joint" type="revolute"><parent link="r_elbow_flex_link"/><child link="r_forearm_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3.1416" upper="3.1416" effort="30" velocity="2"/></joint>
  <link name="r_forearm_roll_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0010667" iyy="0.0046034" izz="0.0046034" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.1605 0 0"/><geometry><box size="0.221 0.08 0.08"/></geometry><material name="r_forearm_roll_link_m"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision><origin xyz="0.1605 0 0"/><geometry><box size="0.221 0.08 0.08"/></geometry></collision>
  </link>
  <joint name="r_wrist_flex_joint" type="revolute"><parent link="r_forearm_roll_link"/><child link="r_wrist_flex_link"/><origin xyz="0.321 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.094" upper="0" effort="30" velocity="2"/></joint>
  <link name="r_wrist_flex_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.0006" iyy="0.0006" izz="0.0006" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.06 0.06 0.06"/></geometry><material name="r_wrist_flex_link_m"><color rgba="0.55 0.55 0.6 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.06 0.06 0.06"/></geometry></collision>
  </link>
  <joint name="r_wrist_roll_joint" type="revolute"><parent link="r_wrist_flex_link"/><child link="r_wrist_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3.1416" upper="3.1416" effort="30" velocity="2"/></joint>
  <link name="r_wrist_roll_link"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="r_palm_joint" type="fixed"><parent link="r_wrist_roll_link"/><child link="r_palm_link"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="r_palm_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/><inertia ixx="0.00037083" iyy="0.00051254" izz="0.00067504" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.0495 0 0"/><geometry><box size="0.099 0.08 0.05"/></geometry><material name="r_palm_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0.0495 0 0"/><geometry><box size="0.099 0.08 0.05"/></geometry></collision>
  </link>
  <joint name="r_gripper_l_finger_joint" type="prismatic"><parent link="r_palm_link"/><child link="r_gripper_l_finger_link"/><origin xyz="0.099 0.005 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.045" effort="20" velocity="0.2"/></joint>
  <link name="r_gripper_l_finger_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.1"/><inertia ixx="6.0417e-06" iyy="7.4217e-05" izz="6.9842e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.0455 0.005 0"/><geometry><box size="0.091 0.01 0.025"/></geometry><material name="r_gripper_l_finger_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0.0455 0.005 0"/><geometry><box size="0.091 0.01 0.025"/></geometry></collision>
  </link>
  <joint name="r_gripper_r_finger_joint" type="prismatic"><parent link="r_palm_link"/><child link="r_gripper_r_finger_link"/><origin xyz="0.099 -0.005 0" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.045" effort="20" velocity="0.2"/></joint>
  <link name="r_gripper_r_finger_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.1"/><inertia ixx="6.0417e-06" iyy="7.4217e-05" izz="6.9842e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.0455 -0.005 0"/><geometry><box size="0.091 0.01 0.025"/></geometry><material name="r_gripper_r_finger_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
    <collision><origin xyz="0.0455 -0.005 0"/><geometry><box size="0.091 0.01 0.025"/></geometry></collision>
  </link>
  <joint name="r_tool_joint" type="fixed"><parent link="r_palm_link"/><child link="r_tool_frame"/><origin xyz="0.18 0 0" rpy="0 0 0"/></joint>
  <link name="r_tool_frame"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="head_pan_joint" type="revolute"><parent link="torso_lift_link"/><child link="head_pan_link"/><origin xyz="0 0 0.38" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="10" velocity="3"/></joint>
  <link name="head_pan_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/><inertia ixx="0.00041667" iyy="0.00041667" izz="0.00053333" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.08 0.08 0.06"/></geometry><material name="head_pan_link_m"><color rgba="0.2 0.2 0.22 1"/></material></visual>
  </link>
  <joint name="head_tilt_joint" type="revolute"><parent link="head_pan_link"/><child link="head_tilt_link"/><origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.47" upper="1.2" effort="10" velocity="3"/></joint>
  <link name="head_tilt_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/><inertia ixx="0.0030833" iyy="0.00086667" izz="0.0034167" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.03 0 0.03"/><geometry><box size="0.12 0.26 0.08"/></geometry><material name="head_tilt_link_m"><color rgba="0.2 0.35 0.7 1"/></material></visual>
  </link>
  <joint name="camera_joint" type="fixed"><parent link="head_tilt_link"/><child link="camera"/><origin xyz="0.08 0 0.05" rpy="0 0 0"/></joint>
  <link name="camera"><inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1.6667e-07" iyy="1.6667e-07" izz="1.6667e-07" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>
