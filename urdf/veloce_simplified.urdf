<?xml version="1.0" ?>
<!-- Generated from models/veloce/veloce.urdf.xacro rotor_inertia:=from_params simplified:=true by `parallel-dyn build-urdf`. Do not edit. -->
<robot name="veloce">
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
        <cylinder length="0.01" radius="0.135"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <!-- plate: part A on the floating joint, part B on plate_h -->
  <link name="plate">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.001" iyz="0.0" izz="0.001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.005"/>
      <geometry>
        <box size="0.096 0.06 0.01"/>
      </geometry>
      <material name="yellow"/>
    </visual>
  </link>
  <joint name="plate_free" type="floating">
    <parent link="base"/>
    <child link="plate"/>
  </joint>
  <link name="plate_lower">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.399"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.001" iyz="0.0" izz="0.001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.005"/>
      <geometry>
        <box size="0.06 0.096 0.01"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="plate_h" type="prismatic">
    <parent link="plate"/>
    <child link="plate_lower"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.0" lower="-0.03" upper="0.03" velocity="100.0"/>
  </joint>
  <link name="arm1">
    <inertial>
      <origin rpy="0 0 0" xyz="0.1 0 0"/>
      <mass value="0.541"/>
      <inertia ixx="0.00251" ixy="0" ixz="0" iyy="0.006803333333333334" iyz="0" izz="0.004303333333333334"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.1 0 0"/>
      <geometry>
        <cylinder length="0.2" radius="0.012"/>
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
      <origin rpy="1.5707963267948966 0 0" xyz="0.2 0 0"/>
      <geometry>
        <cylinder length="0.06" radius="0.012"/>
      </geometry>
      <material name="red"/>
    </visual>
  </link>
  <joint name="q1" type="revolute">
    <parent link="base"/>
    <child link="arm1"/>
    <origin rpy="0 0 0.0" xyz="0.135 0.0 0.0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="127.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="57.59586531581288"/>
  </joint>
  <link name="bar1a_cross"/>
  <joint name="bar1a_u1" type="revolute">
    <parent link="arm1"/>
    <child link="bar1a_cross"/>
    <origin rpy="0 0 0" xyz="0.2 0.03 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar1a">
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.265"/>
      <geometry>
        <cylinder length="0.53" radius="0.005"/>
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
  <link name="bar1a_elbow_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar1a_elbow_mass_joint" type="fixed">
    <parent link="arm1"/>
    <child link="bar1a_elbow_mass"/>
    <origin rpy="0 0 0" xyz="0.2 0.03 0.0"/>
  </joint>
  <link name="bar1a_plate_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar1a_plate_mass_joint" type="fixed">
    <parent link="plate"/>
    <child link="bar1a_plate_mass"/>
    <origin rpy="0 0 0" xyz="0.048 0.03 0.0"/>
  </joint>
  <loop_closure name="bar1a_S" type="spherical">
    <link1 link="bar1a" rpy="0 0 0" xyz="0 0 -0.53"/>
    <link2 link="plate" rpy="0 0 0" xyz="0.048 0.03 0.0"/>
  </loop_closure>
  <link name="bar1b_cross"/>
  <joint name="bar1b_u1" type="revolute">
    <parent link="arm1"/>
    <child link="bar1b_cross"/>
    <origin rpy="0 0 0" xyz="0.2 -0.03 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar1b">
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.265"/>
      <geometry>
        <cylinder length="0.53" radius="0.005"/>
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
  <link name="bar1b_elbow_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar1b_elbow_mass_joint" type="fixed">
    <parent link="arm1"/>
    <child link="bar1b_elbow_mass"/>
    <origin rpy="0 0 0" xyz="0.2 -0.03 0.0"/>
  </joint>
  <link name="bar1b_plate_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar1b_plate_mass_joint" type="fixed">
    <parent link="plate"/>
    <child link="bar1b_plate_mass"/>
    <origin rpy="0 0 0" xyz="0.048 -0.03 0.0"/>
  </joint>
  <loop_closure name="bar1b_S" type="spherical">
    <link1 link="bar1b" rpy="0 0 0" xyz="0 0 -0.53"/>
    <link2 link="plate" rpy="0 0 0" xyz="0.048 -0.03 0.0"/>
  </loop_closure>
  <link name="arm2">
    <inertial>
      <origin rpy="0 0 0" xyz="0.1 0 0"/>
      <mass value="0.541"/>
      <inertia ixx="0.00251" ixy="0" ixz="0" iyy="0.006803333333333334" iyz="0" izz="0.004303333333333334"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.1 0 0"/>
      <geometry>
        <cylinder length="0.2" radius="0.012"/>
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
      <origin rpy="1.5707963267948966 0 0" xyz="0.2 0 0"/>
      <geometry>
        <cylinder length="0.06" radius="0.012"/>
      </geometry>
      <material name="red"/>
    </visual>
  </link>
  <joint name="q2" type="revolute">
    <parent link="base"/>
    <child link="arm2"/>
    <origin rpy="0 0 1.5707963267948966" xyz="0.0 0.135 0.0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="127.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="57.59586531581288"/>
  </joint>
  <link name="bar2a_cross"/>
  <joint name="bar2a_u1" type="revolute">
    <parent link="arm2"/>
    <child link="bar2a_cross"/>
    <origin rpy="0 0 0" xyz="0.2 0.03 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar2a">
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.265"/>
      <geometry>
        <cylinder length="0.53" radius="0.005"/>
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
  <link name="bar2a_elbow_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar2a_elbow_mass_joint" type="fixed">
    <parent link="arm2"/>
    <child link="bar2a_elbow_mass"/>
    <origin rpy="0 0 0" xyz="0.2 0.03 0.0"/>
  </joint>
  <link name="bar2a_plate_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar2a_plate_mass_joint" type="fixed">
    <parent link="plate_lower"/>
    <child link="bar2a_plate_mass"/>
    <origin rpy="0 0 0" xyz="-0.03 0.048 0.0"/>
  </joint>
  <loop_closure name="bar2a_S" type="spherical">
    <link1 link="bar2a" rpy="0 0 0" xyz="0 0 -0.53"/>
    <link2 link="plate_lower" rpy="0 0 0" xyz="-0.03 0.048 0.0"/>
  </loop_closure>
  <link name="bar2b_cross"/>
  <joint name="bar2b_u1" type="revolute">
    <parent link="arm2"/>
    <child link="bar2b_cross"/>
    <origin rpy="0 0 0" xyz="0.2 -0.03 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar2b">
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.265"/>
      <geometry>
        <cylinder length="0.53" radius="0.005"/>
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
  <link name="bar2b_elbow_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar2b_elbow_mass_joint" type="fixed">
    <parent link="arm2"/>
    <child link="bar2b_elbow_mass"/>
    <origin rpy="0 0 0" xyz="0.2 -0.03 0.0"/>
  </joint>
  <link name="bar2b_plate_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar2b_plate_mass_joint" type="fixed">
    <parent link="plate_lower"/>
    <child link="bar2b_plate_mass"/>
    <origin rpy="0 0 0" xyz="0.03 0.048 0.0"/>
  </joint>
  <loop_closure name="bar2b_S" type="spherical">
    <link1 link="bar2b" rpy="0 0 0" xyz="0 0 -0.53"/>
    <link2 link="plate_lower" rpy="0 0 0" xyz="0.03 0.048 0.0"/>
  </loop_closure>
  <link name="arm3">
    <inertial>
      <origin rpy="0 0 0" xyz="0.1 0 0"/>
      <mass value="0.541"/>
      <inertia ixx="0.00251" ixy="0" ixz="0" iyy="0.006803333333333334" iyz="0" izz="0.004303333333333334"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.1 0 0"/>
      <geometry>
        <cylinder length="0.2" radius="0.012"/>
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
      <origin rpy="1.5707963267948966 0 0" xyz="0.2 0 0"/>
      <geometry>
        <cylinder length="0.06" radius="0.012"/>
      </geometry>
      <material name="red"/>
    </visual>
  </link>
  <joint name="q3" type="revolute">
    <parent link="base"/>
    <child link="arm3"/>
    <origin rpy="0 0 3.141592653589793" xyz="-0.135 0.0 0.0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="127.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="57.59586531581288"/>
  </joint>
  <link name="bar3a_cross"/>
  <joint name="bar3a_u1" type="revolute">
    <parent link="arm3"/>
    <child link="bar3a_cross"/>
    <origin rpy="0 0 0" xyz="0.2 0.03 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar3a">
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.265"/>
      <geometry>
        <cylinder length="0.53" radius="0.005"/>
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
  <link name="bar3a_elbow_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar3a_elbow_mass_joint" type="fixed">
    <parent link="arm3"/>
    <child link="bar3a_elbow_mass"/>
    <origin rpy="0 0 0" xyz="0.2 0.03 0.0"/>
  </joint>
  <link name="bar3a_plate_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar3a_plate_mass_joint" type="fixed">
    <parent link="plate"/>
    <child link="bar3a_plate_mass"/>
    <origin rpy="0 0 0" xyz="-0.048 -0.03 0.0"/>
  </joint>
  <loop_closure name="bar3a_S" type="spherical">
    <link1 link="bar3a" rpy="0 0 0" xyz="0 0 -0.53"/>
    <link2 link="plate" rpy="0 0 0" xyz="-0.048 -0.03 0.0"/>
  </loop_closure>
  <link name="bar3b_cross"/>
  <joint name="bar3b_u1" type="revolute">
    <parent link="arm3"/>
    <child link="bar3b_cross"/>
    <origin rpy="0 0 0" xyz="0.2 -0.03 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar3b">
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.265"/>
      <geometry>
        <cylinder length="0.53" radius="0.005"/>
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
  <link name="bar3b_elbow_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar3b_elbow_mass_joint" type="fixed">
    <parent link="arm3"/>
    <child link="bar3b_elbow_mass"/>
    <origin rpy="0 0 0" xyz="0.2 -0.03 0.0"/>
  </joint>
  <link name="bar3b_plate_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar3b_plate_mass_joint" type="fixed">
    <parent link="plate"/>
    <child link="bar3b_plate_mass"/>
    <origin rpy="0 0 0" xyz="-0.048 0.03 0.0"/>
  </joint>
  <loop_closure name="bar3b_S" type="spherical">
    <link1 link="bar3b" rpy="0 0 0" xyz="0 0 -0.53"/>
    <link2 link="plate" rpy="0 0 0" xyz="-0.048 0.03 0.0"/>
  </loop_closure>
  <link name="arm4">
    <inertial>
      <origin rpy="0 0 0" xyz="0.1 0 0"/>
      <mass value="0.541"/>
      <inertia ixx="0.00251" ixy="0" ixz="0" iyy="0.006803333333333334" iyz="0" izz="0.004303333333333334"/>
    </inertial>
    <visual>
      <origin rpy="0 1.5707963267948966 0" xyz="0.1 0 0"/>
      <geometry>
        <cylinder length="0.2" radius="0.012"/>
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
      <origin rpy="1.5707963267948966 0 0" xyz="0.2 0 0"/>
      <geometry>
        <cylinder length="0.06" radius="0.012"/>
      </geometry>
      <material name="red"/>
    </visual>
  </link>
  <joint name="q4" type="revolute">
    <parent link="base"/>
    <child link="arm4"/>
    <origin rpy="0 0 4.71238898038469" xyz="0.0 -0.135 0.0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="127.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="57.59586531581288"/>
  </joint>
  <link name="bar4a_cross"/>
  <joint name="bar4a_u1" type="revolute">
    <parent link="arm4"/>
    <child link="bar4a_cross"/>
    <origin rpy="0 0 0" xyz="0.2 0.03 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar4a">
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.265"/>
      <geometry>
        <cylinder length="0.53" radius="0.005"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="bar4a_u2" type="revolute">
    <parent link="bar4a_cross"/>
    <child link="bar4a"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar4a_elbow_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar4a_elbow_mass_joint" type="fixed">
    <parent link="arm4"/>
    <child link="bar4a_elbow_mass"/>
    <origin rpy="0 0 0" xyz="0.2 0.03 0.0"/>
  </joint>
  <link name="bar4a_plate_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar4a_plate_mass_joint" type="fixed">
    <parent link="plate_lower"/>
    <child link="bar4a_plate_mass"/>
    <origin rpy="0 0 0" xyz="0.03 -0.048 0.0"/>
  </joint>
  <loop_closure name="bar4a_S" type="spherical">
    <link1 link="bar4a" rpy="0 0 0" xyz="0 0 -0.53"/>
    <link2 link="plate_lower" rpy="0 0 0" xyz="0.03 -0.048 0.0"/>
  </loop_closure>
  <link name="bar4b_cross"/>
  <joint name="bar4b_u1" type="revolute">
    <parent link="arm4"/>
    <child link="bar4b_cross"/>
    <origin rpy="0 0 0" xyz="0.2 -0.03 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar4b">
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.265"/>
      <geometry>
        <cylinder length="0.53" radius="0.005"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="bar4b_u2" type="revolute">
    <parent link="bar4b_cross"/>
    <child link="bar4b"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-6.283185307179586" upper="6.283185307179586" velocity="100.0"/>
  </joint>
  <link name="bar4b_elbow_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar4b_elbow_mass_joint" type="fixed">
    <parent link="arm4"/>
    <child link="bar4b_elbow_mass"/>
    <origin rpy="0 0 0" xyz="0.2 -0.03 0.0"/>
  </joint>
  <link name="bar4b_plate_mass">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.008"/>
      </geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="bar4b_plate_mass_joint" type="fixed">
    <parent link="plate_lower"/>
    <child link="bar4b_plate_mass"/>
    <origin rpy="0 0 0" xyz="-0.03 -0.048 0.0"/>
  </joint>
  <loop_closure name="bar4b_S" type="spherical">
    <link1 link="bar4b" rpy="0 0 0" xyz="0 0 -0.53"/>
    <link2 link="plate_lower" rpy="0 0 0" xyz="-0.03 -0.048 0.0"/>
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
  <transmission name="q4_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="q4">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="q4_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <task coordinates="x y z" link="plate">
    <joint_coordinate joint="plate_h" name="s" scale="125.66370614359172"/>
  </task>
  <!-- starting guess: the symmetric pose with all arms at home_q -->
  <home>
    <joint name="plate_free" value="0 0 -0.4455681766015163 0 0 0 1"/>
    <joint name="q1" value="0.0"/>
    <joint name="bar1a_u1" value="0.5722315337038426"/>
    <joint name="bar1b_u1" value="0.5722315337038426"/>
    <joint name="q2" value="0.0"/>
    <joint name="bar2a_u1" value="0.5722315337038426"/>
    <joint name="bar2b_u1" value="0.5722315337038426"/>
    <joint name="q3" value="0.0"/>
    <joint name="bar3a_u1" value="0.5722315337038426"/>
    <joint name="bar3b_u1" value="0.5722315337038426"/>
    <joint name="q4" value="0.0"/>
    <joint name="bar4a_u1" value="0.5722315337038426"/>
    <joint name="bar4b_u1" value="0.5722315337038426"/>
  </home>
</robot>
