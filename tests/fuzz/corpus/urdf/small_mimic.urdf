<?xml version="1.0"?>
<robot name="small">
  <link name="base">
    <inertial><origin xyz="0 0 0.05"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><box size="0.1 0.1 0.1"/></geometry><material name="grey"><color rgba="0.5 0.5 0.5 1"/></material></visual>
    <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <link name="upper">
    <inertial><origin xyz="0 0 0.2"/><mass value="1.0"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.001"/></inertial>
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.03" length="0.4"/></geometry></collision>
  </link>
  <link name="slider">
    <inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <link name="finger_a">
    <inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><geometry><mesh filename="meshes/lwr_link_7.stl" scale="0.2 0.2 0.2"/></geometry></collision>
  </link>
  <link name="finger_b">
    <inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <link name="tool"/>
  <joint name="shoulder" type="continuous">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.1" rpy="0 0 0.3"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="upper"/><child link="slider"/><origin xyz="0 0 0.4"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.1" effort="50" velocity="0.5"/><dynamics damping="0.1" friction="0.0"/>
  </joint>
  <joint name="fa" type="revolute">
    <parent link="slider"/><child link="finger_a"/><origin xyz="0 0.02 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="2" velocity="3"/>
  </joint>
  <joint name="fb" type="revolute">
    <parent link="slider"/><child link="finger_b"/><origin xyz="0 -0.02 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="1.57" effort="2" velocity="3"/><mimic joint="fa" multiplier="1.0" offset="0.0"/>
  </joint>
  <joint name="tool_fixed" type="fixed">
    <parent link="finger_a"/><child link="tool"/><origin xyz="0 0 0.05"/>
  </joint>
</robot>
