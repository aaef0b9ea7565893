<?xml version="1.0" ?>
<!-- Generated from models/gough_stewart/gough_stewart.urdf.xacro by `parallel-dyn build-urdf`. Do not edit. -->
<robot name="gough_stewart">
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
      <origin rpy="0 0 0" xyz="-1.5 -3.700743415417188e-17 -0.060000000000000005"/>
      <geometry>
        <cylinder length="0.02" radius="1.6"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <link name="platform">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.08" ixy="0.0" ixz="0.0" iyy="0.08" iyz="0.0" izz="0.08"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.4"/>
      <geometry>
        <cylinder length="0.03" radius="0.65"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.025"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="orange"/>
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
    <origin rpy="0 0 0" xyz="-2.12 1.374 0.0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg1_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0.25 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00625" ixy="0.0" ixz="0.0" iyy="0.00625" iyz="0.0" izz="0.00625"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.45 0 0"/>
      <geometry>
        <cylinder length="0.9" radius="0.04"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="leg1_phi" type="revolute">
    <parent link="leg1_yaw"/>
    <child link="leg1_cyl"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg1_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.25 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00625" ixy="0.0" ixz="0.0" iyy="0.00625" iyz="0.0" izz="0.00625"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="-0.65 0 0"/>
      <geometry>
        <cylinder length="1.3" radius="0.025"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="leg1_l" type="prismatic">
    <parent link="leg1_cyl"/>
    <child link="leg1_rod"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="1000.0" lower="0.3" upper="3.5" velocity="10.0"/>
  </joint>
  <loop_closure name="leg1_S" type="spherical">
    <link1 link="leg1_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="0.17 0.595 -0.4"/>
  </loop_closure>
  <link name="leg2_yaw"/>
  <joint name="leg2_theta" type="revolute">
    <parent link="base"/>
    <child link="leg2_yaw"/>
    <origin rpy="0 0 0" xyz="-2.38 1.224 0.0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg2_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0.25 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00625" ixy="0.0" ixz="0.0" iyy="0.00625" iyz="0.0" izz="0.00625"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.45 0 0"/>
      <geometry>
        <cylinder length="0.9" radius="0.04"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="leg2_phi" type="revolute">
    <parent link="leg2_yaw"/>
    <child link="leg2_cyl"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg2_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.25 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00625" ixy="0.0" ixz="0.0" iyy="0.00625" iyz="0.0" izz="0.00625"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="-0.65 0 0"/>
      <geometry>
        <cylinder length="1.3" radius="0.025"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="leg2_l" type="prismatic">
    <parent link="leg2_cyl"/>
    <child link="leg2_rod"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="1000.0" lower="0.3" upper="3.5" velocity="10.0"/>
  </joint>
  <loop_closure name="leg2_S" type="spherical">
    <link1 link="leg2_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="-0.6 0.15 -0.4"/>
  </loop_closure>
  <link name="leg3_yaw"/>
  <joint name="leg3_theta" type="revolute">
    <parent link="base"/>
    <child link="leg3_yaw"/>
    <origin rpy="0 0 0" xyz="-2.38 -1.224 0.0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg3_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0.25 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00625" ixy="0.0" ixz="0.0" iyy="0.00625" iyz="0.0" izz="0.00625"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.45 0 0"/>
      <geometry>
        <cylinder length="0.9" radius="0.04"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="leg3_phi" type="revolute">
    <parent link="leg3_yaw"/>
    <child link="leg3_cyl"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg3_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.25 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00625" ixy="0.0" ixz="0.0" iyy="0.00625" iyz="0.0" izz="0.00625"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="-0.65 0 0"/>
      <geometry>
        <cylinder length="1.3" radius="0.025"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="leg3_l" type="prismatic">
    <parent link="leg3_cyl"/>
    <child link="leg3_rod"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="1000.0" lower="0.3" upper="3.5" velocity="10.0"/>
  </joint>
  <loop_closure name="leg3_S" type="spherical">
    <link1 link="leg3_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="-0.6 -0.15 -0.4"/>
  </loop_closure>
  <link name="leg4_yaw"/>
  <joint name="leg4_theta" type="revolute">
    <parent link="base"/>
    <child link="leg4_yaw"/>
    <origin rpy="0 0 0" xyz="-2.12 -1.374 0.0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg4_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0.25 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00625" ixy="0.0" ixz="0.0" iyy="0.00625" iyz="0.0" izz="0.00625"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.45 0 0"/>
      <geometry>
        <cylinder length="0.9" radius="0.04"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="leg4_phi" type="revolute">
    <parent link="leg4_yaw"/>
    <child link="leg4_cyl"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg4_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.25 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00625" ixy="0.0" ixz="0.0" iyy="0.00625" iyz="0.0" izz="0.00625"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="-0.65 0 0"/>
      <geometry>
        <cylinder length="1.3" radius="0.025"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="leg4_l" type="prismatic">
    <parent link="leg4_cyl"/>
    <child link="leg4_rod"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="1000.0" lower="0.3" upper="3.5" velocity="10.0"/>
  </joint>
  <loop_closure name="leg4_S" type="spherical">
    <link1 link="leg4_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="0.17 -0.595 -0.4"/>
  </loop_closure>
  <link name="leg5_yaw"/>
  <joint name="leg5_theta" type="revolute">
    <parent link="base"/>
    <child link="leg5_yaw"/>
    <origin rpy="0 0 0" xyz="0.0 -0.15 0.0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg5_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0.25 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00625" ixy="0.0" ixz="0.0" iyy="0.00625" iyz="0.0" izz="0.00625"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.45 0 0"/>
      <geometry>
        <cylinder length="0.9" radius="0.04"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="leg5_phi" type="revolute">
    <parent link="leg5_yaw"/>
    <child link="leg5_cyl"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg5_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.25 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00625" ixy="0.0" ixz="0.0" iyy="0.00625" iyz="0.0" izz="0.00625"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="-0.65 0 0"/>
      <geometry>
        <cylinder length="1.3" radius="0.025"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="leg5_l" type="prismatic">
    <parent link="leg5_cyl"/>
    <child link="leg5_rod"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="1000.0" lower="0.3" upper="3.5" velocity="10.0"/>
  </joint>
  <loop_closure name="leg5_S" type="spherical">
    <link1 link="leg5_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="0.43 -0.445 -0.4"/>
  </loop_closure>
  <link name="leg6_yaw"/>
  <joint name="leg6_theta" type="revolute">
    <parent link="base"/>
    <child link="leg6_yaw"/>
    <origin rpy="0 0 0" xyz="0.0 0.15 0.0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg6_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0.25 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00625" ixy="0.0" ixz="0.0" iyy="0.00625" iyz="0.0" izz="0.00625"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.45 0 0"/>
      <geometry>
        <cylinder length="0.9" radius="0.04"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="leg6_phi" type="revolute">
    <parent link="leg6_yaw"/>
    <child link="leg6_cyl"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="leg6_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.25 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00625" ixy="0.0" ixz="0.0" iyy="0.00625" iyz="0.0" izz="0.00625"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="-0.65 0 0"/>
      <geometry>
        <cylinder length="1.3" radius="0.025"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="leg6_l" type="prismatic">
    <parent link="leg6_cyl"/>
    <child link="leg6_rod"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="1000.0" lower="0.3" upper="3.5" velocity="10.0"/>
  </joint>
  <loop_closure name="leg6_S" type="spherical">
    <link1 link="leg6_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="0.43 0.445 -0.4"/>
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
  <transmission name="leg2_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg2_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg2_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="leg3_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg3_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg3_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="leg4_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg4_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg4_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="leg5_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="leg5_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="leg5_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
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
    <joint name="platform_free" value="-1.5 0.0 1.0 0 0 0 1"/>
    <joint name="leg1_theta" value="-0.778387443332423"/>
    <joint name="leg1_phi" value="0.4957485399197614"/>
    <joint name="leg1_l" value="1.261325096872333"/>
    <joint name="leg2_theta" value="-1.3157655547007008"/>
    <joint name="leg2_phi" value="0.49558970347887776"/>
    <joint name="leg2_l" value="1.2616956843866909"/>
    <joint name="leg3_theta" value="1.3157655547007008"/>
    <joint name="leg3_phi" value="0.49558970347887776"/>
    <joint name="leg3_l" value="1.2616956843866909"/>
    <joint name="leg4_theta" value="0.778387443332423"/>
    <joint name="leg4_phi" value="0.4957485399197614"/>
    <joint name="leg4_l" value="1.261325096872333"/>
    <joint name="leg5_theta" value="-2.8725749062357377"/>
    <joint name="leg5_phi" value="0.4955813836652085"/>
    <joint name="leg5_l" value="1.2617151025489073"/>
    <joint name="leg6_theta" value="2.8725749062357377"/>
    <joint name="leg6_phi" value="0.4955813836652085"/>
    <joint name="leg6_l" value="1.2617151025489073"/>
  </home>
</robot>
