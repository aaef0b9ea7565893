<?xml version="1.0"?>
<robot name="wide_open_gs_compare" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- 6-UPS Gough-Stewart scaled to the Wide-Open robot (params.yaml). z up, gravity -z.
       Leg 2j+1 (j = 0, 1, 2) joins the base joint at 120 j + beta to the platform joint at 120 j + 60 - beta,
       leg 2j+2 the base joint at 120 (j + 1) - beta to the platform joint at 120 j + 60 + beta [deg].
       Tree per leg: base -> leg{i}_theta (about z at a_i) -> leg{i}_phi (about -y: raises the leg)
       -> leg{i}_cyl -> leg{i}_l (actuated, along the leg) -> leg{i}_rod (frame origin = S-joint centre);
       base -> platform_free (floating) -> platform. Loops: leg{i}_S on the platform point d_i. -->
  <xacro:include filename="../common.xacro"/>
  <xacro:property name="P" value="${xacro.load_yaml('params.yaml')}" lazy_eval="false"/>
  <xacro:property name="rb" value="${P.base_radius.value}"/>
  <xacro:property name="rp" value="${P.platform_radius.value}"/>
  <xacro:property name="h0" value="${P.home_height.value}"/>
  <xacro:property name="be" value="${P.pair_half_angle.value}"/>
  <xacro:property name="lim" value="${P.revolute_limit.value}"/>
  <xacro:colours/>

  <link name="base"/>
  <link name="platform">
    <xacro:inertial_tensor m="${P.m_platform.value}" I="${P.I_platform.value}"/>
    <xacro:visual_cylinder_z length="0.02" radius="${rp}" material="yellow" z0="-0.01"/>
  </link>
  <joint name="platform_free" type="floating">
    <parent link="base"/>
    <child link="platform"/>
  </joint>

  <!-- leg i: base angle ab, platform angle ap [rad] -->
  <xacro:macro name="leg" params="i ab ap">
    <xacro:property name="a" value="${[rb * cos(ab), rb * sin(ab), 0.0]}"/>
    <xacro:property name="d" value="${[rp * cos(ap), rp * sin(ap), 0.0]}"/>
    <xacro:property name="lv" value="${[d[0] - a[0], d[1] - a[1], h0]}"/>
    <link name="leg${i}_yaw"/>
    <joint name="leg${i}_theta" type="revolute">
      <parent link="base"/>
      <child link="leg${i}_yaw"/>
      <origin xyz="${vec(a)}" rpy="0 0 0"/>
      <axis xyz="0 0 1"/>
      <limit lower="${-lim}" upper="${lim}" effort="${P.passive_effort.value}" velocity="${P.passive_velocity.value}"/>
    </joint>
    <link name="leg${i}_cyl">
      <xacro:inertial_tensor m="${P.m_cylinder.value}" I="${P.I_cylinder.value}" xyz="${P.l_cylinder.value / 2} 0 0"/>
      <xacro:visual_cylinder_x length="${P.l_cylinder.value}" radius="${P.vis_cylinder_radius.value}" material="blue"/>
      <xacro:visual_sphere radius="${P.vis_joint_radius.value}" material="dark"/>
    </link>
    <joint name="leg${i}_phi" type="revolute">
      <parent link="leg${i}_yaw"/>
      <child link="leg${i}_cyl"/>
      <axis xyz="0 -1 0"/>
      <limit lower="${-lim}" upper="${lim}" effort="${P.passive_effort.value}" velocity="${P.passive_velocity.value}"/>
    </joint>
    <link name="leg${i}_rod">
      <xacro:inertial_tensor m="${P.m_rod.value}" I="${P.I_rod.value}" xyz="${-P.l_rod.value / 2} 0 0"/>
      <xacro:visual_cylinder_x length="${P.l_rod.value}" radius="${P.vis_rod_radius.value}" material="grey"
                               x0="${-P.l_rod.value}"/>
      <xacro:visual_sphere radius="${P.vis_joint_radius.value}" material="orange"/>
    </link>
    <joint name="leg${i}_l" type="prismatic">
      <parent link="leg${i}_cyl"/>
      <child link="leg${i}_rod"/>
      <axis xyz="1 0 0"/>
      <limit lower="${P.stroke_min.value}" upper="${P.stroke_max.value}"
             effort="${P.actuator_force.value}" velocity="${P.actuator_velocity.value}"/>
    </joint>
    <loop_closure name="leg${i}_S" type="spherical">
      <link1 link="leg${i}_rod" xyz="0 0 0" rpy="0 0 0"/>
      <link2 link="platform" xyz="${vec(d)}" rpy="0 0 0"/>
    </loop_closure>
    <xacro:actuator name="leg${i}" joint="leg${i}_l"/>
  </xacro:macro>

  <xacro:leg i="1" ab="${be}" ap="${pi / 3 - be}"/>
  <xacro:leg i="2" ab="${2 * pi / 3 - be}" ap="${pi / 3 + be}"/>
  <xacro:leg i="3" ab="${2 * pi / 3 + be}" ap="${pi - be}"/>
  <xacro:leg i="4" ab="${4 * pi / 3 - be}" ap="${pi + be}"/>
  <xacro:leg i="5" ab="${4 * pi / 3 + be}" ap="${5 * pi / 3 - be}"/>
  <xacro:leg i="6" ab="${2 * pi - be}" ap="${5 * pi / 3 + be}"/>

  <task link="platform" coordinates="x y z roll pitch yaw"/>

  <xacro:macro name="leg_home" params="i ab ap">
    <xacro:property name="lv" value="${[rp * cos(ap) - rb * cos(ab), rp * sin(ap) - rb * sin(ab), h0]}"/>
    <joint name="leg${i}_theta" value="${atan2(lv[1], lv[0])}"/>
    <joint name="leg${i}_phi" value="${atan2(lv[2], sqrt(lv[0]**2 + lv[1]**2))}"/>
    <joint name="leg${i}_l" value="${sqrt(lv[0]**2 + lv[1]**2 + lv[2]**2)}"/>
  </xacro:macro>
  <home>
    <joint name="platform_free" value="0 0 ${h0} 0 0 0 1"/>
    <xacro:leg_home i="1" ab="${be}" ap="${pi / 3 - be}"/>
    <xacro:leg_home i="2" ab="${2 * pi / 3 - be}" ap="${pi / 3 + be}"/>
    <xacro:leg_home i="3" ab="${2 * pi / 3 + be}" ap="${pi - be}"/>
    <xacro:leg_home i="4" ab="${4 * pi / 3 - be}" ap="${pi + be}"/>
    <xacro:leg_home i="5" ab="${4 * pi / 3 + be}" ap="${5 * pi / 3 - be}"/>
    <xacro:leg_home i="6" ab="${2 * pi - be}" ap="${5 * pi / 3 + be}"/>
  </home>
</robot>
