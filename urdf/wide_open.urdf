<?xml version="1.0" ?>
<!-- Generated from models/wide_open/wide_open.urdf.xacro by `parallel-dyn build-urdf`. Do not edit. -->
<robot name="wide_open">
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
      <origin rpy="0 0 2.356194490192345" xyz="0.15 0.15 -0.035"/>
      <geometry>
        <box size="0.42426406871192845 0.04 0.02"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 -2.356194490192345" xyz="-0.14999999999999997 0.15000000000000002 -0.035"/>
      <geometry>
        <box size="0.42426406871192845 0.04 0.02"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <link name="platform">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.05" ixy="0.0" ixz="0.0" iyy="0.05" iyz="0.0" izz="0.09"/>
    </inertial>
    <visual>
      <origin rpy="0 0 2.356194490192345" xyz="0.1 0.1 0"/>
      <geometry>
        <box size="0.282842712474619 0.04 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 -2.356194490192345" xyz="-0.09999999999999999 0.10000000000000003 0"/>
      <geometry>
        <box size="0.282842712474619 0.04 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.0125"/>
      </geometry>
      <material name="red"/>
    </visual>
  </link>
  <joint name="platform_free" type="floating">
    <parent link="base"/>
    <child link="platform"/>
  </joint>
  <link name="leg1_stage">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00083" ixy="0.0" ixz="0.0" iyy="0.00083" iyz="0.0" izz="0.00144"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.0125"/>
      <geometry>
        <cylinder length="0.025" radius="0.05"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="leg1_azimuth" type="revolute">
    <parent link="base"/>
    <child link="leg1_stage"/>
    <origin rpy="0 0 3.141592653589793" xyz="0.3 0.0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="60.0" lower="-0.7853981633974483" upper="0.7853981633974483" velocity="1.0"/>
  </joint>
  <link name="leg1_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0.14 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00054" ixy="0.0" ixz="0.0" iyy="0.00784" iyz="0.0" izz="0.00784"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.14 0 0"/>
      <geometry>
        <cylinder length="0.28" radius="0.03"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.025"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="leg1_elevation" type="revolute">
    <parent link="leg1_stage"/>
    <child link="leg1_cyl"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="0.0" lower="0.5235987755982988" upper="2.6179938779914944" velocity="100.0"/>
  </joint>
  <link name="leg1_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.14 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="6.8e-05" ixy="0.0" ixz="0.0" iyy="0.00392" iyz="0.0" izz="0.00392"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="-0.14 0 0"/>
      <geometry>
        <cylinder length="0.28" radius="0.015"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.025"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="leg1_d" type="prismatic">
    <parent link="leg1_cyl"/>
    <child link="leg1_rod"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="1500.0" lower="0.28" upper="0.55" velocity="0.03"/>
  </joint>
  <loop_closure name="leg1_S" type="spherical">
    <link1 link="leg1_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="0.2 0.0 0.0"/>
  </loop_closure>
  <link name="leg2_stage">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00083" ixy="0.0" ixz="0.0" iyy="0.00083" iyz="0.0" izz="0.00144"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.0125"/>
      <geometry>
        <cylinder length="0.025" radius="0.05"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="leg2_azimuth" type="revolute">
    <parent link="base"/>
    <child link="leg2_stage"/>
    <origin rpy="0 0 4.71238898038469" xyz="1.8369701987210297e-17 0.3 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="60.0" lower="-0.7853981633974483" upper="0.7853981633974483" velocity="1.0"/>
  </joint>
  <link name="leg2_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0.14 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00054" ixy="0.0" ixz="0.0" iyy="0.00784" iyz="0.0" izz="0.00784"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.14 0 0"/>
      <geometry>
        <cylinder length="0.28" radius="0.03"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.025"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="leg2_elevation" type="revolute">
    <parent link="leg2_stage"/>
    <child link="leg2_cyl"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="0.0" lower="0.5235987755982988" upper="2.6179938779914944" velocity="100.0"/>
  </joint>
  <link name="leg2_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.14 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="6.8e-05" ixy="0.0" ixz="0.0" iyy="0.00392" iyz="0.0" izz="0.00392"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="-0.14 0 0"/>
      <geometry>
        <cylinder length="0.28" radius="0.015"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.025"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="leg2_d" type="prismatic">
    <parent link="leg2_cyl"/>
    <child link="leg2_rod"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="1500.0" lower="0.28" upper="0.55" velocity="0.03"/>
  </joint>
  <loop_closure name="leg2_S" type="spherical">
    <link1 link="leg2_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="0.0 0.2 0.0"/>
  </loop_closure>
  <link name="leg3_stage">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00083" ixy="0.0" ixz="0.0" iyy="0.00083" iyz="0.0" izz="0.00144"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.0125"/>
      <geometry>
        <cylinder length="0.025" radius="0.05"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="leg3_azimuth" type="revolute">
    <parent link="base"/>
    <child link="leg3_stage"/>
    <origin rpy="0 0 6.283185307179586" xyz="-0.3 3.6739403974420595e-17 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="60.0" lower="-0.7853981633974483" upper="0.7853981633974483" velocity="1.0"/>
  </joint>
  <link name="leg3_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0.14 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00054" ixy="0.0" ixz="0.0" iyy="0.00784" iyz="0.0" izz="0.00784"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.14 0 0"/>
      <geometry>
        <cylinder length="0.28" radius="0.03"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.025"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="leg3_elevation" type="revolute">
    <parent link="leg3_stage"/>
    <child link="leg3_cyl"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="0.0" lower="0.5235987755982988" upper="2.6179938779914944" velocity="100.0"/>
  </joint>
  <link name="leg3_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.14 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="6.8e-05" ixy="0.0" ixz="0.0" iyy="0.00392" iyz="0.0" izz="0.00392"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="-0.14 0 0"/>
      <geometry>
        <cylinder length="0.28" radius="0.015"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.025"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="leg3_d" type="prismatic">
    <parent link="leg3_cyl"/>
    <child link="leg3_rod"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="1500.0" lower="0.28" upper="0.55" velocity="0.03"/>
  </joint>
  <loop_closure name="leg3_S" type="spherical">
    <link1 link="leg3_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="-0.2 0.0 0.0"/>
  </loop_closure>
  <transmission name="leg1_azimuth_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg1_azimuth">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg1_azimuth_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="leg1_d_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg1_d">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg1_d_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="leg2_azimuth_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg2_azimuth">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg2_azimuth_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="leg2_d_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg2_d">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg2_d_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="leg3_azimuth_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg3_azimuth">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg3_azimuth_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="leg3_d_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg3_d">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg3_d_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <task coordinates="x y z roll pitch yaw" link="platform"/>
  <home>
    <joint name="platform_free" value="0 0 0.35 0 0 0 1"/>
    <joint name="leg1_elevation" value="1.2924966677897853"/>
    <joint name="leg1_d" value="0.36400549446402586"/>
    <joint name="leg2_elevation" value="1.2924966677897853"/>
    <joint name="leg2_d" value="0.36400549446402586"/>
    <joint name="leg3_elevation" value="1.2924966677897853"/>
    <joint name="leg3_d" value="0.36400549446402586"/>
  </home>
</robot>
