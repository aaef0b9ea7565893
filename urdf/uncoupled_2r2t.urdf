<?xml version="1.0" ?>
<!-- Generated from models/uncoupled_2r2t/uncoupled_2r2t.urdf.xacro by `parallel-dyn build-urdf`. Do not edit. -->
<robot name="uncoupled_2r2t">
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
      <origin rpy="0 0 0" xyz="0 0 -0.04"/>
      <geometry>
        <box size="0.77 0.77 0.02"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <link name="l1_slide_x">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0017000000000000001" ixy="0" ixz="0" iyy="0.0017000000000000001" iyz="0" izz="0.0025000000000000005"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.1 0.1 0.06"/>
      </geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="l1_px" type="prismatic">
    <parent link="base"/>
    <child link="l1_slide_x"/>
    <origin rpy="0 0 0" xyz="0.0 -0.35 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="500.0" lower="-0.6" upper="0.6" velocity="2.0"/>
  </joint>
  <link name="l1_slide_y">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0017000000000000001" ixy="0" ixz="0" iyy="0.0017000000000000001" iyz="0" izz="0.0025000000000000005"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.1 0.1 0.06"/>
      </geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="l1_py" type="prismatic">
    <parent link="l1_slide_x"/>
    <child link="l1_slide_y"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-0.6" upper="0.6" velocity="2.0"/>
  </joint>
  <link name="l1_cross">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="5.333333333333334e-05" ixy="0" ixz="0" iyy="5.333333333333334e-05" iyz="0" izz="5.333333333333334e-05"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.04 0.04 0.04"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="l1_rx" type="revolute">
    <parent link="l1_slide_y"/>
    <child link="l1_cross"/>
    <origin rpy="0 0 0" xyz="0.0 0.35 0.4"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="6.0"/>
  </joint>
  <link name="platform">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.012187499999999999" ixy="0" ixz="0" iyy="0.012187499999999999" iyz="0" izz="0.023999999999999997"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.03"/>
      <geometry>
        <box size="0.24 0.24 0.03"/>
      </geometry>
      <material name="yellow"/>
    </visual>
  </link>
  <joint name="l1_ry" type="revolute">
    <parent link="l1_cross"/>
    <child link="platform"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="6.0"/>
  </joint>
  <link name="l2_slide_y">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0017000000000000001" ixy="0" ixz="0" iyy="0.0017000000000000001" iyz="0" izz="0.0025000000000000005"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.1 0.1 0.06"/>
      </geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="l2_py" type="prismatic">
    <parent link="base"/>
    <child link="l2_slide_y"/>
    <origin rpy="0 0 0" xyz="-0.35 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit effort="500.0" lower="-0.6" upper="0.6" velocity="2.0"/>
  </joint>
  <link name="l2_slide_x">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0017000000000000001" ixy="0" ixz="0" iyy="0.0017000000000000001" iyz="0" izz="0.0025000000000000005"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.1 0.1 0.06"/>
      </geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="l2_px" type="prismatic">
    <parent link="l2_slide_y"/>
    <child link="l2_slide_x"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-0.6" upper="0.6" velocity="2.0"/>
  </joint>
  <link name="l2_cross">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="5.333333333333334e-05" ixy="0" ixz="0" iyy="5.333333333333334e-05" iyz="0" izz="5.333333333333334e-05"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.04 0.04 0.04"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="l2_rx" type="revolute">
    <parent link="l2_slide_x"/>
    <child link="l2_cross"/>
    <origin rpy="0 0 0" xyz="0.35 0.0 0.4"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="6.0"/>
  </joint>
  <link name="l2_end">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="5.333333333333334e-05" ixy="0" ixz="0" iyy="5.333333333333334e-05" iyz="0" izz="5.333333333333334e-05"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.04 0.04 0.04"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="l2_ry" type="revolute">
    <parent link="l2_cross"/>
    <child link="l2_end"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="6.0"/>
  </joint>
  <loop_closure name="l2_weld" type="weld">
    <link1 link="l2_end" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="0 0 0"/>
  </loop_closure>
  <link name="l3_arm">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00048" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0012"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.12 0.06 0.06"/>
      </geometry>
      <material name="red"/>
    </visual>
  </link>
  <joint name="l3_rx" type="revolute">
    <parent link="base"/>
    <child link="l3_arm"/>
    <origin rpy="0 0 0" xyz="0.0 0.35 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="100.0" lower="-1.2" upper="1.2" velocity="6.0"/>
  </joint>
  <link name="l3_s1">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0017000000000000001" ixy="0" ixz="0" iyy="0.0017000000000000001" iyz="0" izz="0.0025000000000000005"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.1 0.1 0.06"/>
      </geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="l3_px" type="prismatic">
    <parent link="l3_arm"/>
    <child link="l3_s1"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-0.6" upper="0.6" velocity="2.0"/>
  </joint>
  <link name="l3_s2">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0017000000000000001" ixy="0" ixz="0" iyy="0.0017000000000000001" iyz="0" izz="0.0025000000000000005"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.1 0.1 0.06"/>
      </geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="l3_py" type="prismatic">
    <parent link="l3_s1"/>
    <child link="l3_s2"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-0.6" upper="0.6" velocity="2.0"/>
  </joint>
  <link name="l3_s3">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0017000000000000001" ixy="0" ixz="0" iyy="0.0017000000000000001" iyz="0" izz="0.0025000000000000005"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.1 0.1 0.06"/>
      </geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="l3_pz" type="prismatic">
    <parent link="l3_s2"/>
    <child link="l3_s3"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0.0" lower="-0.6" upper="0.6" velocity="2.0"/>
  </joint>
  <link name="l3_end">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="5.333333333333334e-05" ixy="0" ixz="0" iyy="5.333333333333334e-05" iyz="0" izz="5.333333333333334e-05"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.04 0.04 0.04"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="l3_ry" type="revolute">
    <parent link="l3_s3"/>
    <child link="l3_end"/>
    <origin rpy="0 0 0" xyz="0.0 -0.35 0.4"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="6.0"/>
  </joint>
  <loop_closure name="l3_weld" type="weld">
    <link1 link="l3_end" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="0 0 0"/>
  </loop_closure>
  <link name="l4_s1">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0017000000000000001" ixy="0" ixz="0" iyy="0.0017000000000000001" iyz="0" izz="0.0025000000000000005"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.1 0.1 0.06"/>
      </geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="l4_pz" type="prismatic">
    <parent link="base"/>
    <child link="l4_s1"/>
    <origin rpy="0 0 0" xyz="0.35 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit effort="500.0" lower="-0.6" upper="0.6" velocity="2.0"/>
  </joint>
  <link name="l4_s2">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0017000000000000001" ixy="0" ixz="0" iyy="0.0017000000000000001" iyz="0" izz="0.0025000000000000005"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.1 0.1 0.06"/>
      </geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="l4_px" type="prismatic">
    <parent link="l4_s1"/>
    <child link="l4_s2"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-0.6" upper="0.6" velocity="2.0"/>
  </joint>
  <link name="l4_s3">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0017000000000000001" ixy="0" ixz="0" iyy="0.0017000000000000001" iyz="0" izz="0.0025000000000000005"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.1 0.1 0.06"/>
      </geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="l4_py" type="prismatic">
    <parent link="l4_s2"/>
    <child link="l4_s3"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-0.6" upper="0.6" velocity="2.0"/>
  </joint>
  <link name="l4_cross">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="5.333333333333334e-05" ixy="0" ixz="0" iyy="5.333333333333334e-05" iyz="0" izz="5.333333333333334e-05"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.04 0.04 0.04"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="l4_rx" type="revolute">
    <parent link="l4_s3"/>
    <child link="l4_cross"/>
    <origin rpy="0 0 0" xyz="-0.5 0.0 0.4"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="6.0"/>
  </joint>
  <link name="l4_end">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="5.333333333333334e-05" ixy="0" ixz="0" iyy="5.333333333333334e-05" iyz="0" izz="5.333333333333334e-05"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <box size="0.04 0.04 0.04"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="l4_ry" type="revolute">
    <parent link="l4_cross"/>
    <child link="l4_end"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="6.0"/>
  </joint>
  <loop_closure name="l4_weld" type="weld">
    <link1 link="l4_end" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="platform" rpy="0 0 0" xyz="-0.15 0.0 0.0"/>
  </loop_closure>
  <transmission name="x_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="l1_px">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="x_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="y_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="l2_py">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="y_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="alpha_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="l3_rx">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="alpha_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="beta_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="l4_pz">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="beta_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <task coordinates="x y" link="platform">
    <joint_coordinate joint="l1_rx" name="alpha" scale="1"/>
    <joint_coordinate joint="l1_ry" name="beta" scale="1"/>
  </task>
</robot>
