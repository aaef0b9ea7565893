<?xml version="1.0"?>
<!-- Helpers shared by the robot descriptions: number formatting, inertials, primitive visuals, colours. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">

  <!-- "x y z" text of a 3-vector, rounded to 1e-15 m so that cos(pi/2) prints as 0.0 -->
  <xacro:property name="vec" value="${lambda v: ' '.join(str(round(float(x), 15) + 0.0) for x in v)}"/>

  <!-- inertial from a mass [kg], a 3x3 tensor about the CM [kg*m^2] and the CM position (text "x y z") -->
  <xacro:macro name="inertial_tensor" params="m I xyz:='0 0 0'">
    <inertial>
      <origin xyz="${xyz}" rpy="0 0 0"/>
      <mass value="${m}"/>
      <inertia ixx="${I[0][0]}" ixy="${I[0][1]}" ixz="${I[0][2]}" iyy="${I[1][1]}" iyz="${I[1][2]}" izz="${I[2][2]}"/>
    </inertial>
  </xacro:macro>

  <!-- inertial with a diagonal tensor about the CM -->
  <xacro:macro name="inertial_diag" params="m ixx iyy izz xyz:='0 0 0'">
    <inertial>
      <origin xyz="${xyz}" rpy="0 0 0"/>
      <mass value="${m}"/>
      <inertia ixx="${ixx}" ixy="0" ixz="0" iyy="${iyy}" iyz="0" izz="${izz}"/>
    </inertial>
  </xacro:macro>

  <!-- visual cylinder along the local x axis, from x = x0 to x = x0 + length -->
  <xacro:macro name="visual_cylinder_x" params="length radius material x0:=0">
    <visual>
      <origin xyz="${x0 + length / 2} 0 0" rpy="0 ${pi / 2} 0"/>
      <geometry><cylinder radius="${radius}" length="${length}"/></geometry>
      <material name="${material}"/>
    </visual>
  </xacro:macro>

  <!-- visual cylinder along the local z axis, from z = z0 to z = z0 + length -->
  <xacro:macro name="visual_cylinder_z" params="length radius material z0:=0 xy:='0 0'">
    <visual>
      <origin xyz="${xy} ${z0 + length / 2}" rpy="0 0 0"/>
      <geometry><cylinder radius="${radius}" length="${length}"/></geometry>
      <material name="${material}"/>
    </visual>
  </xacro:macro>

  <!-- visual cylinder along the local y axis, centred at xyz (a motor, a hub) -->
  <xacro:macro name="visual_cylinder_y" params="length radius material xyz:='0 0 0'">
    <visual>
      <origin xyz="${xyz}" rpy="${pi / 2} 0 0"/>
      <geometry><cylinder radius="${radius}" length="${length}"/></geometry>
      <material name="${material}"/>
    </visual>
  </xacro:macro>

  <xacro:macro name="visual_box" params="size material xyz:='0 0 0'">
    <visual>
      <origin xyz="${xyz}" rpy="0 0 0"/>
      <geometry><box size="${size}"/></geometry>
      <material name="${material}"/>
    </visual>
  </xacro:macro>

  <xacro:macro name="visual_sphere" params="radius material xyz:='0 0 0'">
    <visual>
      <origin xyz="${xyz}" rpy="0 0 0"/>
      <geometry><sphere radius="${radius}"/></geometry>
      <material name="${material}"/>
    </visual>
  </xacro:macro>

  <!-- a standard SimpleTransmission: marks `joint` as actuated (the order of these elements is q_a) -->
  <xacro:macro name="actuator" params="name joint">
    <transmission name="${name}_transmission">
      <type>transmission_interface/SimpleTransmission</type>
      <joint name="${joint}"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
      <actuator name="${name}_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
    </transmission>
  </xacro:macro>

  <!-- <home> entries of a Delta-like robot (arms q{i}, parallelogram bars bar{i}{a|b}) in its symmetric pose:
       every arm at q0, the platform centred below the base, the bars (u1 about y) pointing at it; the u2 joints
       stay 0. In the plane of chain i (u_i, z): elbow (rb + L cos q0, L sin q0), platform point (rp, zh). -->
  <xacro:macro name="delta_home" params="n platform_joint rb rp L l q0">
    <xacro:property name="bx" value="${rp - rb - L * cos(q0)}"/>
    <xacro:property name="bz" value="${-sqrt(l**2 - bx**2)}"/>
    <!-- bar direction in the arm frame Ry(-q0): Ry(q0) (bx, 0, bz) = l (-sin beta, 0, -cos beta) -->
    <xacro:property name="beta" value="${atan2(-(bx * cos(q0) + bz * sin(q0)), -(-bx * sin(q0) + bz * cos(q0)))}"/>
    <joint name="${platform_joint}" value="0 0 ${L * sin(q0) + bz} 0 0 0 1"/>
    <xacro:delta_home_chain i="1" n="${n}" q0="${q0}" beta="${beta}"/>
  </xacro:macro>
  <xacro:macro name="delta_home_chain" params="i n q0 beta">
    <joint name="q${i}" value="${q0}"/>
    <joint name="bar${i}a_u1" value="${beta}"/>
    <joint name="bar${i}b_u1" value="${beta}"/>
    <xacro:if value="${i &lt; n}">
      <xacro:delta_home_chain i="${i + 1}" n="${n}" q0="${q0}" beta="${beta}"/>
    </xacro:if>
  </xacro:macro>

  <xacro:macro name="colours">
    <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
    <material name="dark"><color rgba="0.2 0.2 0.2 1"/></material>
    <material name="red"><color rgba="0.8 0.2 0.2 1"/></material>
    <material name="blue"><color rgba="0.2 0.4 0.8 1"/></material>
    <material name="yellow"><color rgba="0.9 0.8 0.2 1"/></material>
    <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>
    <material name="black"><color rgba="0.05 0.05 0.05 1"/></material>
  </xacro:macro>
</robot>
