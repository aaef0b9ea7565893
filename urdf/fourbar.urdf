<?xml version="1.0" ?>
<!-- Generated from models/fourbar/fourbar.urdf.xacro by `parallel-dyn build-urdf`. Do not edit. -->
<robot name="fourbar">
  <material name="grey">
    <color rgba="0.6 0.6 0.6 1"/>
  </material>
  <material name="dark">
    <color rgba="0.2 0.2 0.2 1"/>
  </material>
  <material name="red">
    <color rgba="0.8 0.2 0.2 1"/>
  </material>
  <material name="blue">
    <color rgba="0.2 0.4 0.8 1"/>
  </material>
  <material name="yellow">
    <color rgba="0.9 0.8 0.2 1"/>
  </material>
  <material name="orange">
    <color rgba="0.9 0.5 0.1 1"/>
  </material>
  <material name="black">
    <color rgba="0.05 0.05 0.05 1"/>
  </material>
  <link name="base">
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.5 0 0"/>
      <geometry>
        <cylinder length="1.0" radius="0.005"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <link name="crank">
    <inertial>
      <origin rpy="0 0 0" xyz="0.15 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="0.00375" iyz="0" izz="0.00375"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.15 0 0"/>
      <geometry>
        <cylinder length="0.3" radius="0.01"/>
      </geometry>
      <material name="red"/>
    </visual>
  </link>
  <joint name="crank_joint" type="revolute">
    <parent link="base"/>
    <child link="crank"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="100.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="coupler">
    <inertial>
      <origin rpy="0 0 0" xyz="0.5 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="0.08333333333333333" iyz="0" izz="0.08333333333333333"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.5 0 0"/>
      <geometry>
        <cylinder length="1.0" radius="0.01"/>
      </geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="coupler_joint" type="revolute">
    <parent link="crank"/>
    <child link="coupler"/>
    <origin rpy="0 0 0" xyz="0.3 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="rocker">
    <inertial>
      <origin rpy="0 0 0" xyz="0.4 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="0.04266666666666668" iyz="0" izz="0.04266666666666668"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.4 0 0"/>
      <geometry>
        <cylinder length="0.8" radius="0.01"/>
      </geometry>
      <material name="yellow"/>
    </visual>
  </link>
  <joint name="rocker_joint" type="revolute">
    <parent link="base"/>
    <child link="rocker"/>
    <origin rpy="0 0 0" xyz="1.0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <loop_closure name="loop" type="spherical">
    <link1 link="coupler" rpy="0 0 0" xyz="1.0 0 0"/>
    <link2 link="rocker" rpy="0 0 0" xyz="0.8 0 0"/>
  </loop_closure>
  <transmission name="crank_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="crank_joint">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="crank_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <task coordinates="" link="rocker">
    <joint_coordinate joint="rocker_joint" name="phi" scale="1"/>
  </task>
  <home>
    <joint name="crank_joint" value="0.3"/>
    <joint name="coupler_joint" value="0.49131073963259536"/>
    <joint name="rocker_joint" value="1.5839034897726167"/>
  </home>
</robot>
