<?xml version="1.0"?>
<robot name="fourbar" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- Planar four-bar in the xz plane, joint axes along y, gravity -z.
       base -> crank_joint (at the origin) -> crank -> coupler_joint (at the crank tip) -> coupler;
       base -> rocker_joint (at (ground_length, 0, 0)) -> rocker. Bars lie along their local +x.
       Loop `loop`: coupler tip on rocker tip. Actuated: crank_joint. Task: the rocker angle phi. -->
  <xacro:include filename="../common.xacro"/>
  <xacro:property name="P" value="${xacro.load_yaml('params.yaml')}" lazy_eval="false"/>
  <xacro:property name="lim" value="${P.revolute_limit.value}"/>

  <xacro:colours/>

  <xacro:macro name="bar" params="name length m material">
    <link name="${name}">
      <xacro:inertial_diag m="${m}" ixx="${P.bar_axial_inertia.value}" iyy="${m * length**2 / 12}"
                           izz="${m * length**2 / 12}" xyz="${length / 2} 0 0"/>
      <xacro:visual_cylinder_x length="${length}" radius="${P.vis_bar_radius.value}" material="${material}"/>
    </link>
  </xacro:macro>

  <xacro:macro name="pivot" params="name parent child x effort velocity">
    <joint name="${name}" type="revolute">
      <parent link="${parent}"/>
      <child link="${child}"/>
      <origin xyz="${x} 0 0" rpy="0 0 0"/>
      <axis xyz="0 1 0"/>
      <limit lower="${-lim}" upper="${lim}" effort="${effort}" velocity="${velocity}"/>
    </joint>
  </xacro:macro>

  <link name="base">
    <xacro:visual_cylinder_x length="${P.ground_length.value}" radius="${P.vis_bar_radius.value / 2}" material="grey"/>
  </link>

  <xacro:bar name="crank" length="${P.crank_length.value}" m="${P.crank_mass.value}" material="red"/>
  <xacro:pivot name="crank_joint" parent="base" child="crank" x="0"
               effort="${P.actuator_effort.value}" velocity="${P.actuator_velocity.value}"/>
  <xacro:bar name="coupler" length="${P.coupler_length.value}" m="${P.coupler_mass.value}" material="blue"/>
  <xacro:pivot name="coupler_joint" parent="crank" child="coupler" x="${P.crank_length.value}"
               effort="${P.passive_effort.value}" velocity="${P.passive_velocity.value}"/>
  <xacro:bar name="rocker" length="${P.rocker_length.value}" m="${P.rocker_mass.value}" material="yellow"/>
  <xacro:pivot name="rocker_joint" parent="base" child="rocker" x="${P.ground_length.value}"
               effort="${P.passive_effort.value}" velocity="${P.passive_velocity.value}"/>

  <loop_closure name="loop" type="spherical">
    <link1 link="coupler" xyz="${P.coupler_length.value} 0 0" rpy="0 0 0"/>
    <link2 link="rocker" xyz="${P.rocker_length.value} 0 0" rpy="0 0 0"/>
  </loop_closure>

  <xacro:actuator name="crank" joint="crank_joint"/>

  <task link="rocker" coordinates="">
    <joint_coordinate name="phi" joint="rocker_joint" scale="1"/>
  </task>

  <!-- starting guess: crank at home_crank, loop closed exactly (rocker tip below the ground line).
       A link at joint angle phi about y points along (cos phi, 0, -sin phi): phi = atan2(-dz, dx). -->
  <xacro:property name="t" value="${P.home_crank.value}"/>
  <xacro:property name="Px" value="${P.crank_length.value * cos(t)}"/>
  <xacro:property name="Pz" value="${-P.crank_length.value * sin(t)}"/>
  <xacro:property name="d" value="${sqrt((Px - P.ground_length.value)**2 + Pz**2)}"/>
  <xacro:property name="gam" value="${acos((d**2 + P.rocker_length.value**2 - P.coupler_length.value**2)
                                            / (2 * d * P.rocker_length.value))}"/>
  <xacro:property name="phi_r" value="${atan2(-Pz, Px - P.ground_length.value) - gam}"/>
  <xacro:property name="Qx" value="${P.ground_length.value + P.rocker_length.value * cos(phi_r)}"/>
  <xacro:property name="Qz" value="${-P.rocker_length.value * sin(phi_r)}"/>
  <home>
    <joint name="crank_joint" value="${t}"/>
    <joint name="coupler_joint" value="${atan2(-(Qz - Pz), Qx - Px) - t}"/>
    <joint name="rocker_joint" value="${atan2(sin(phi_r), cos(phi_r))}"/>
  </home>
</robot>
