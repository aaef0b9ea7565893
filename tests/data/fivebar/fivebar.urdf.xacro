<?xml version="1.0"?>
<robot name="fivebar" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="base_width" value="0.3"/>
  <xacro:property name="L1" value="0.25"/>   <!-- proximal length [m] -->
  <xacro:property name="L2" value="0.35"/>   <!-- distal length [m] -->
  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <material name="red"><color rgba="0.8 0.2 0.2 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.8 1"/></material>
  <material name="yellow"><color rgba="0.9 0.8 0.2 1"/></material>

  <!-- a bar along its local +x: mass m [kg], length l [m], axes of rotation along y -->
  <xacro:macro name="bar" params="name l m r material">
    <link name="${name}">
      <inertial><origin xyz="${l / 2} 0 0"/><mass value="${m}"/>
        <inertia ixx="1e-6" ixy="0" ixz="0" iyy="${m * l * l / 12}" iyz="0" izz="${m * l * l / 12}"/></inertial>
      <visual><origin xyz="${l / 2} 0 0" rpy="0 ${pi / 2} 0"/>
        <geometry><cylinder length="${l}" radius="${r}"/></geometry><material name="${material}"/></visual>
    </link>
  </xacro:macro>
  <xacro:macro name="pivot" params="name parent child x effort">
    <joint name="${name}" type="revolute">
      <parent link="${parent}"/><child link="${child}"/><origin xyz="${x} 0 0"/><axis xyz="0 1 0"/>
      <limit lower="${-2 * pi}" upper="${2 * pi}" effort="${effort}" velocity="20"/>
    </joint>
  </xacro:macro>
  <xacro:macro name="arm" params="i x0 material">
    <xacro:bar name="proximal${i}" l="${L1}" m="0.3" r="0.012" material="${material}"/>
    <xacro:pivot name="motor${i}" parent="base" child="proximal${i}" x="${x0}" effort="20"/>
    <xacro:bar name="distal${i}" l="${L2}" m="0.2" r="0.008" material="grey"/>
    <xacro:pivot name="elbow${i}" parent="proximal${i}" child="distal${i}" x="${L1}" effort="0"/>
    <transmission name="motor${i}_transmission">
      <type>transmission_interface/SimpleTransmission</type>
      <joint name="motor${i}"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
      <actuator name="motor${i}_drive"><mechanicalReduction>1</mechanicalReduction></actuator>
    </transmission>
  </xacro:macro>

  <link name="base">
    <visual><origin xyz="${base_width / 2} 0 0" rpy="0 ${pi / 2} 0"/>
      <geometry><cylinder length="${base_width}" radius="0.01"/></geometry><material name="grey"/></visual>
  </link>
  <xacro:arm i="1" x0="0" material="red"/>
  <xacro:arm i="2" x0="${base_width}" material="blue"/>
  <link name="tip"><visual><geometry><sphere radius="0.02"/></geometry><material name="yellow"/></visual></link>
  <joint name="tip_fixed" type="fixed"><parent link="distal1"/><child link="tip"/><origin xyz="${L2} 0 0"/></joint>

  <!-- the pin closing the loop: arm 1's tip on the end of arm 2's distal link -->
  <loop_closure name="tip_pin" type="spherical">
    <link1 link="tip" xyz="0 0 0"/>
    <link2 link="distal2" xyz="${L2} 0 0"/>
  </loop_closure>
  <task link="tip" coordinates="x z"/>
  <home>
    <joint name="motor1" value="-2.0"/><joint name="elbow1" value="1.2"/>
    <joint name="motor2" value="-1.1"/><joint name="elbow2" value="-1.2"/>
  </home>
</robot>
