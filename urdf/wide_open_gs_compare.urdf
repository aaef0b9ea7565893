<?xml version="1.0" ?>
<!-- Generated from models/wide_open_gs_compare/wide_open_gs_compare.urdf.xacro by `parallel-dyn build-urdf`. Do not edit. -->
<robot name="wide_open_gs_compare">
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
  <link name="base"/>
  <link name="platform">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.05" ixy="0.0" ixz="0.0" iyy="0.05" iyz="0.0" izz="0.09"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.0"/>
      <geometry>
        <cylinder length="0.02" radius="0.2"/>
      </geometry>
      <material name="yellow"/>
    </visual>
  </link>
  <joint name="platform_free" type="floating">
    <parent link="base"/>
    <child link="platform"/>
  </joint>
  <link name="leg1_yaw"/>
  <joint name="leg1_theta" type="revolute">
    <parent link="base"/>
    <child link="leg1_yaw"/>
    <origin rpy="0 0 0" xyz="0.289777747886721 0.077645713530756 0.0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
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
  <joint name="leg1_phi" type="revolute">
    <parent link="leg1_yaw"/>
    <child link="leg1_cyl"/>
    <axis xyz="0 -1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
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
  <joint name="leg1_l" type="prismatic">
    <parent link="leg1_cyl"/>
    <child link="leg1_rod"/>
    <axis xyz="1 0 0"/>
    <limit effort="1500.0" lower="0.28" upper="0.55" velocity="0.03"/>
  </joint>
  <loop_closure name="leg1_S" type="spherical">
    <link1 link="leg1_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="0.14142135623731 0.14142135623731 0.0"/>
  </loop_closure>
  <transmission name="leg1_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg1_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg1_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="leg2_yaw"/>
  <joint name="leg2_theta" type="revolute">
    <parent link="base"/>
    <child link="leg2_yaw"/>
    <origin rpy="0 0 0" xyz="-0.077645713530756 0.289777747886721 0.0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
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
  <joint name="leg2_phi" type="revolute">
    <parent link="leg2_yaw"/>
    <child link="leg2_cyl"/>
    <axis xyz="0 -1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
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
  <joint name="leg2_l" type="prismatic">
    <parent link="leg2_cyl"/>
    <child link="leg2_rod"/>
    <axis xyz="1 0 0"/>
    <limit effort="1500.0" lower="0.28" upper="0.55" velocity="0.03"/>
  </joint>
  <loop_closure name="leg2_S" type="spherical">
    <link1 link="leg2_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="0.051763809020504 0.193185165257814 0.0"/>
  </loop_closure>
  <transmission name="leg2_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg2_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg2_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="leg3_yaw"/>
  <joint name="leg3_theta" type="revolute">
    <parent link="base"/>
    <child link="leg3_yaw"/>
    <origin rpy="0 0 0" xyz="-0.212132034355964 0.212132034355964 0.0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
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
  <joint name="leg3_phi" type="revolute">
    <parent link="leg3_yaw"/>
    <child link="leg3_cyl"/>
    <axis xyz="0 -1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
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
  <joint name="leg3_l" type="prismatic">
    <parent link="leg3_cyl"/>
    <child link="leg3_rod"/>
    <axis xyz="1 0 0"/>
    <limit effort="1500.0" lower="0.28" upper="0.55" velocity="0.03"/>
  </joint>
  <loop_closure name="leg3_S" type="spherical">
    <link1 link="leg3_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="-0.193185165257814 0.051763809020504 0.0"/>
  </loop_closure>
  <transmission name="leg3_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg3_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg3_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="leg4_yaw"/>
  <joint name="leg4_theta" type="revolute">
    <parent link="base"/>
    <child link="leg4_yaw"/>
    <origin rpy="0 0 0" xyz="-0.212132034355964 -0.212132034355964 0.0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg4_cyl">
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
  <joint name="leg4_phi" type="revolute">
    <parent link="leg4_yaw"/>
    <child link="leg4_cyl"/>
    <axis xyz="0 -1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg4_rod">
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
  <joint name="leg4_l" type="prismatic">
    <parent link="leg4_cyl"/>
    <child link="leg4_rod"/>
    <axis xyz="1 0 0"/>
    <limit effort="1500.0" lower="0.28" upper="0.55" velocity="0.03"/>
  </joint>
  <loop_closure name="leg4_S" type="spherical">
    <link1 link="leg4_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="-0.193185165257814 -0.051763809020504 0.0"/>
  </loop_closure>
  <transmission name="leg4_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg4_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg4_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="leg5_yaw"/>
  <joint name="leg5_theta" type="revolute">
    <parent link="base"/>
    <child link="leg5_yaw"/>
    <origin rpy="0 0 0" xyz="-0.077645713530756 -0.28977774788672 0.0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg5_cyl">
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
  <joint name="leg5_phi" type="revolute">
    <parent link="leg5_yaw"/>
    <child link="leg5_cyl"/>
    <axis xyz="0 -1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg5_rod">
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
  <joint name="leg5_l" type="prismatic">
    <parent link="leg5_cyl"/>
    <child link="leg5_rod"/>
    <axis xyz="1 0 0"/>
    <limit effort="1500.0" lower="0.28" upper="0.55" velocity="0.03"/>
  </joint>
  <loop_closure name="leg5_S" type="spherical">
    <link1 link="leg5_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="0.051763809020504 -0.193185165257814 0.0"/>
  </loop_closure>
  <transmission name="leg5_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg5_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg5_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="leg6_yaw"/>
  <joint name="leg6_theta" type="revolute">
    <parent link="base"/>
    <child link="leg6_yaw"/>
    <origin rpy="0 0 0" xyz="0.289777747886721 -0.077645713530756 0.0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg6_cyl">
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
  <joint name="leg6_phi" type="revolute">
    <parent link="leg6_yaw"/>
    <child link="leg6_cyl"/>
    <axis xyz="0 -1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg6_rod">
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
  <joint name="leg6_l" type="prismatic">
    <parent link="leg6_cyl"/>
    <child link="leg6_rod"/>
    <axis xyz="1 0 0"/>
    <limit effort="1500.0" lower="0.28" upper="0.55" velocity="0.03"/>
  </joint>
  <loop_closure name="leg6_S" type="spherical">
    <link1 link="leg6_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="0.141421356237309 -0.14142135623731 0.0"/>
  </loop_closure>
  <transmission name="leg6_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg6_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg6_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <task coordinates="x y z roll pitch yaw" link="platform"/>
  <home>
    <joint name="platform_free" value="0 0 0.35 0 0 0 1"/>
    <joint name="leg1_theta" value="2.7355947529172235"/>
    <joint name="leg1_phi" value="1.1385177909460553"/>
    <joint name="leg1_l" value="0.3854568089239926"/>
    <joint name="leg2_theta" value="-0.6411996505240282"/>
    <joint name="leg2_phi" value="1.1385177909460553"/>
    <joint name="leg2_l" value="0.3854568089239926"/>
    <joint name="leg3_theta" value="-1.4531954518691677"/>
    <joint name="leg3_phi" value="1.1385177909460553"/>
    <joint name="leg3_l" value="0.3854568089239926"/>
    <joint name="leg4_theta" value="1.4531954518691668"/>
    <joint name="leg4_phi" value="1.1385177909460555"/>
    <joint name="leg4_l" value="0.38545680892399253"/>
    <joint name="leg5_theta" value="0.6411996505240264"/>
    <joint name="leg5_phi" value="1.1385177909460547"/>
    <joint name="leg5_l" value="0.3854568089239927"/>
    <joint name="leg6_theta" value="-2.7355947529172235"/>
    <joint name="leg6_phi" value="1.138517790946055"/>
    <joint name="leg6_l" value="0.38545680892399264"/>
  </home>
</robot>
