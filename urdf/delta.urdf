<?xml version="1.0" ?>
<!-- Generated from models/delta/delta.urdf.xacro by `parallel-dyn build-urdf`. Do not edit. -->
<robot name="delta">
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
      <origin rpy="0 0 0" xyz="0 0 0.034999999999999996"/>
      <geometry>
        <cylinder length="0.01" radius="0.2"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <link name="platform">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0001975" ixy="0.0" ixz="0.0" iyy="0.0001975" iyz="0.0" izz="0.000375"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.0"/>
      <geometry>
        <cylinder length="0.02" radius="0.05"/>
      </geometry>
      <material name="yellow"/>
    </visual>
  </link>
  <joint name="platform_free" type="floating">
    <parent link="base"/>
    <child link="platform"/>
  </joint>
  <link name="arm1">
    <inertial>
      <origin rpy="0 0 0" xyz="0.125 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.0020833333333333333" iyz="0" izz="0.0020833333333333333"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.125 0 0"/>
      <geometry>
        <cylinder length="0.25" radius="0.01"/>
      </geometry>
      <material name="red"/>
    </visual>
    <visual>
      <origin rpy="1.5707963267948966 0 0" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.05" radius="0.03"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="1.5707963267948966 0 0" xyz="0.25 0 0"/>
      <geometry>
        <cylinder length="0.08" radius="0.01"/>
      </geometry>
      <material name="red"/>
    </visual>
  </link>
  <joint name="q1" type="revolute">
    <parent link="base"/>
    <child link="arm1"/>
    <origin rpy="0 0 0.0" xyz="0.2 0.0 0.0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="100.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar1a_cross"/>
  <joint name="bar1a_u1" type="revolute">
    <parent link="arm1"/>
    <child link="bar1a_cross"/>
    <origin rpy="0 0 0" xyz="0.25 0.04 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar1a">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.3"/>
      <mass value="0.1"/>
      <inertia ixx="0.0029999999999999996" ixy="0" ixz="0" iyy="0.0029999999999999996" iyz="0" izz="1e-06"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.3"/>
      <geometry>
        <cylinder length="0.6" radius="0.006"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="bar1a_u2" type="revolute">
    <parent link="bar1a_cross"/>
    <child link="bar1a"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <loop_closure name="bar1a_S" type="spherical">
    <link1 link="bar1a" rpy="0 0 0" xyz="0 0 -0.6"/>
    <link2 link="platform" rpy="0 0 0" xyz="0.05 0.04 0.0"/>
  </loop_closure>
  <link name="bar1b_cross"/>
  <joint name="bar1b_u1" type="revolute">
    <parent link="arm1"/>
    <child link="bar1b_cross"/>
    <origin rpy="0 0 0" xyz="0.25 -0.04 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar1b">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.3"/>
      <mass value="0.1"/>
      <inertia ixx="0.0029999999999999996" ixy="0" ixz="0" iyy="0.0029999999999999996" iyz="0" izz="1e-06"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.3"/>
      <geometry>
        <cylinder length="0.6" radius="0.006"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="bar1b_u2" type="revolute">
    <parent link="bar1b_cross"/>
    <child link="bar1b"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <loop_closure name="bar1b_S" type="spherical">
    <link1 link="bar1b" rpy="0 0 0" xyz="0 0 -0.6"/>
    <link2 link="platform" rpy="0 0 0" xyz="0.05 -0.04 0.0"/>
  </loop_closure>
  <link name="arm2">
    <inertial>
      <origin rpy="0 0 0" xyz="0.125 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.0020833333333333333" iyz="0" izz="0.0020833333333333333"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.125 0 0"/>
      <geometry>
        <cylinder length="0.25" radius="0.01"/>
      </geometry>
      <material name="red"/>
    </visual>
    <visual>
      <origin rpy="1.5707963267948966 0 0" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.05" radius="0.03"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="1.5707963267948966 0 0" xyz="0.25 0 0"/>
      <geometry>
        <cylinder length="0.08" radius="0.01"/>
      </geometry>
      <material name="red"/>
    </visual>
  </link>
  <joint name="q2" type="revolute">
    <parent link="base"/>
    <child link="arm2"/>
    <origin rpy="0 0 2.0943951023931953" xyz="-0.1 0.173205080756888 0.0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="100.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar2a_cross"/>
  <joint name="bar2a_u1" type="revolute">
    <parent link="arm2"/>
    <child link="bar2a_cross"/>
    <origin rpy="0 0 0" xyz="0.25 0.04 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar2a">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.3"/>
      <mass value="0.1"/>
      <inertia ixx="0.0029999999999999996" ixy="0" ixz="0" iyy="0.0029999999999999996" iyz="0" izz="1e-06"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.3"/>
      <geometry>
        <cylinder length="0.6" radius="0.006"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="bar2a_u2" type="revolute">
    <parent link="bar2a_cross"/>
    <child link="bar2a"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <loop_closure name="bar2a_S" type="spherical">
    <link1 link="bar2a" rpy="0 0 0" xyz="0 0 -0.6"/>
    <link2 link="platform" rpy="0 0 0" xyz="-0.059641016151378 0.023301270189222 0.0"/>
  </loop_closure>
  <link name="bar2b_cross"/>
  <joint name="bar2b_u1" type="revolute">
    <parent link="arm2"/>
    <child link="bar2b_cross"/>
    <origin rpy="0 0 0" xyz="0.25 -0.04 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar2b">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.3"/>
      <mass value="0.1"/>
      <inertia ixx="0.0029999999999999996" ixy="0" ixz="0" iyy="0.0029999999999999996" iyz="0" izz="1e-06"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.3"/>
      <geometry>
        <cylinder length="0.6" radius="0.006"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="bar2b_u2" type="revolute">
    <parent link="bar2b_cross"/>
    <child link="bar2b"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <loop_closure name="bar2b_S" type="spherical">
    <link1 link="bar2b" rpy="0 0 0" xyz="0 0 -0.6"/>
    <link2 link="platform" rpy="0 0 0" xyz="0.009641016151378 0.063301270189222 0.0"/>
  </loop_closure>
  <link name="arm3">
    <inertial>
      <origin rpy="0 0 0" xyz="0.125 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="0.0020833333333333333" iyz="0" izz="0.0020833333333333333"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.125 0 0"/>
      <geometry>
        <cylinder length="0.25" radius="0.01"/>
      </geometry>
      <material name="red"/>
    </visual>
    <visual>
      <origin rpy="1.5707963267948966 0 0" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.05" radius="0.03"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="1.5707963267948966 0 0" xyz="0.25 0 0"/>
      <geometry>
        <cylinder length="0.08" radius="0.01"/>
      </geometry>
      <material name="red"/>
    </visual>
  </link>
  <joint name="q3" type="revolute">
    <parent link="base"/>
    <child link="arm3"/>
    <origin rpy="0 0 4.1887902047863905" xyz="-0.1 -0.173205080756888 0.0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="100.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar3a_cross"/>
  <joint name="bar3a_u1" type="revolute">
    <parent link="arm3"/>
    <child link="bar3a_cross"/>
    <origin rpy="0 0 0" xyz="0.25 0.04 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar3a">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.3"/>
      <mass value="0.1"/>
      <inertia ixx="0.0029999999999999996" ixy="0" ixz="0" iyy="0.0029999999999999996" iyz="0" izz="1e-06"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.3"/>
      <geometry>
        <cylinder length="0.6" radius="0.006"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="bar3a_u2" type="revolute">
    <parent link="bar3a_cross"/>
    <child link="bar3a"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <loop_closure name="bar3a_S" type="spherical">
    <link1 link="bar3a" rpy="0 0 0" xyz="0 0 -0.6"/>
    <link2 link="platform" rpy="0 0 0" xyz="0.009641016151378 -0.063301270189222 0.0"/>
  </loop_closure>
  <link name="bar3b_cross"/>
  <joint name="bar3b_u1" type="revolute">
    <parent link="arm3"/>
    <child link="bar3b_cross"/>
    <origin rpy="0 0 0" xyz="0.25 -0.04 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar3b">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.3"/>
      <mass value="0.1"/>
      <inertia ixx="0.0029999999999999996" ixy="0" ixz="0" iyy="0.0029999999999999996" iyz="0" izz="1e-06"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.3"/>
      <geometry>
        <cylinder length="0.6" radius="0.006"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="bar3b_u2" type="revolute">
    <parent link="bar3b_cross"/>
    <child link="bar3b"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <loop_closure name="bar3b_S" type="spherical">
    <link1 link="bar3b" rpy="0 0 0" xyz="0 0 -0.6"/>
    <link2 link="platform" rpy="0 0 0" xyz="-0.059641016151378 -0.023301270189222 0.0"/>
  </loop_closure>
  <transmission name="q1_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="q1">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="q1_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="q2_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="q2">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="q2_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="q3_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="q3">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="q3_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <task coordinates="x y z" link="platform"/>
  <!-- starting guess: the symmetric pose with all arms at home_q -->
  <home>
    <joint name="platform_free" value="0 0 -0.44721359549995787 0 0 0 1"/>
    <joint name="q1" value="0.0"/>
    <joint name="bar1a_u1" value="0.7297276562269664"/>
    <joint name="bar1b_u1" value="0.7297276562269664"/>
    <joint name="q2" value="0.0"/>
    <joint name="bar2a_u1" value="0.7297276562269664"/>
    <joint name="bar2b_u1" value="0.7297276562269664"/>
    <joint name="q3" value="0.0"/>
    <joint name="bar3a_u1" value="0.7297276562269664"/>
    <joint name="bar3b_u1" value="0.7297276562269664"/>
  </home>
</robot>
