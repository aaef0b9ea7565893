<?xml version="1.0"?>
<robot name="gough_stewart" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- Gough-Stewart 6-UPS platform, Tsai benchmark (spec 02 Table 1). z up, gravity -z.
       Tree: base -> leg{i}_theta (about z, at a_i) -> leg{i}_yaw -> leg{i}_phi (about -y) -> leg{i}_cyl
             -> leg{i}_l (prismatic along the leg) -> leg{i}_rod, whose frame origin is the S-joint centre;
             base -> platform_free (floating) -> platform (frame = TCP = platform CM).
       The leg frame after the U joint is Rz(theta) Ry(-phi): local x along [c th c ph, s th c ph, s ph].
       Loops: leg{i}_S, the rod's S-joint centre on the platform point d_i. Actuated: leg1_l .. leg6_l. -->
  <xacro:include filename="../common.xacro"/>
  <xacro:property name="P" value="${xacro.load_yaml('params.yaml')}" lazy_eval="false"/>
  <xacro:property name="lim" value="${P.revolute_limit.value}"/>

  <xacro:colours/>

  <!-- base: a disc under the base joints, centred on their centroid -->
  <xacro:property name="base_centre" value="${[python.sum(a[k] for a in P.a.value) / 6 for k in python.range(2)]}"/>
  <link name="base">
    <xacro:visual_cylinder_z length="${P.vis_base_thickness.value}" radius="${P.vis_base_radius.value}" material="grey"
                             xy="${base_centre[0]} ${base_centre[1]}"
                             z0="${-P.vis_joint_radius.value - P.vis_base_thickness.value}"/>
  </link>

  <link name="platform">
    <xacro:property name="Ip" value="${P.I_p.value}"/>
    <xacro:property name="Ic" value="${P.payload_inertia.value}"/>
    <xacro:inertial_tensor m="${P.m_p.value + P.payload_mass.value}"
                           I="${[[Ip[r][c] + Ic[r][c] for c in python.range(3)] for r in python.range(3)]}"/>
    <xacro:visual_cylinder_z length="${P.vis_platform_thickness.value}" radius="${P.vis_platform_radius.value}"
                             material="yellow" z0="${P.d.value[0][2] - P.vis_platform_thickness.value / 2}"/>
    <xacro:visual_cylinder_z length="${-P.d.value[0][2]}" radius="${P.vis_rod_radius.value}"
                             material="yellow" z0="${P.d.value[0][2]}"/>
    <xacro:visual_sphere radius="${P.vis_joint_radius.value}" material="orange"/>
  </link>
  <joint name="platform_free" type="floating">
    <parent link="base"/>
    <child link="platform"/>
  </joint>

  <xacro:macro name="leg" params="i">
    <xacro:property name="a" value="${P.a.value[i - 1]}"/>
    <xacro:property name="d" value="${P.d.value[i - 1]}"/>

    <link name="leg${i}_yaw"/>
    <joint name="leg${i}_theta" type="revolute">
      <parent link="base"/>
      <child link="leg${i}_yaw"/>
      <origin xyz="${vec(a)}" rpy="0 0 0"/>
      <axis xyz="0 0 1"/>
      <limit lower="${-lim}" upper="${lim}" effort="${P.passive_effort.value}" velocity="${P.passive_velocity.value}"/>
    </joint>

    <link name="leg${i}_cyl">
      <xacro:inertial_tensor m="${P.m_i1.value}" I="${P.I_i1.value}" xyz="${P.l_ci1.value} 0 0"/>
      <!-- drawn as a telescope's barrel: the rod (below) slides inside it, connected over the leg lengths
           up to 2.2 m (params.yaml; the physical l_i1, l_i2 of 0.5 m each could not span the legs' 0.9-2.2 m) -->
      <xacro:visual_cylinder_x length="${P.vis_cylinder_length.value}" radius="${P.vis_cylinder_radius.value}" material="blue"/>
      <xacro:visual_sphere radius="${P.vis_joint_radius.value}" material="dark"/>
    </link>
    <joint name="leg${i}_phi" type="revolute">
      <parent link="leg${i}_yaw"/>
      <child link="leg${i}_cyl"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="0 -1 0"/>
      <limit lower="${-lim}" upper="${lim}" effort="${P.passive_effort.value}" velocity="${P.passive_velocity.value}"/>
    </joint>

    <link name="leg${i}_rod">
      <xacro:inertial_tensor m="${P.m_i2.value}" I="${P.I_i2.value}" xyz="${-P.l_ci2.value} 0 0"/>
      <xacro:visual_cylinder_x length="${P.vis_rod_length.value}" radius="${P.vis_rod_radius.value}" material="grey"
                               x0="${-P.vis_rod_length.value}"/>
      <xacro:visual_sphere radius="${P.vis_joint_radius.value}" material="orange"/>
    </link>
    <joint name="leg${i}_l" type="prismatic">
      <parent link="leg${i}_cyl"/>
      <child link="leg${i}_rod"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="1 0 0"/>
      <limit lower="${P.leg_length_min.value}" upper="${P.leg_length_max.value}"
             effort="${P.actuator_effort.value}" velocity="${P.actuator_velocity.value}"/>
    </joint>

    <loop_closure name="leg${i}_S" type="spherical">
      <link1 link="leg${i}_rod" xyz="0 0 0" rpy="0 0 0"/>
      <link2 link="platform" xyz="${vec(d)}" rpy="0 0 0"/>
    </loop_closure>
  </xacro:macro>

  <xacro:leg i="1"/>
  <xacro:leg i="2"/>
  <xacro:leg i="3"/>
  <xacro:leg i="4"/>
  <xacro:leg i="5"/>
  <xacro:leg i="6"/>

  <xacro:actuator name="leg1" joint="leg1_l"/>
  <xacro:actuator name="leg2" joint="leg2_l"/>
  <xacro:actuator name="leg3" joint="leg3_l"/>
  <xacro:actuator name="leg4" joint="leg4_l"/>
  <xacro:actuator name="leg5" joint="leg5_l"/>
  <xacro:actuator name="leg6" joint="leg6_l"/>

  <!-- a robot that includes this file to carry something on the platform sets gs_standalone to false
       before the include and writes its own <task> and <home> (it may call leg_home) -->
  <xacro:property name="gs_standalone" default="true"/>
  <xacro:if value="${gs_standalone}">
  <task link="platform" coordinates="x y z roll pitch yaw"/>
  </xacro:if>

  <!-- starting guess: the home pose, legs pointing at their platform points (exact IK, R = I) -->
  <xacro:macro name="leg_home" params="i">
    <xacro:property name="lv" value="${[P.home_position.value[k] + P.d.value[i - 1][k] - P.a.value[i - 1][k] for k in python.range(3)]}"/>
    <joint name="leg${i}_theta" value="${atan2(lv[1], lv[0])}"/>
    <joint name="leg${i}_phi" value="${atan2(lv[2], sqrt(lv[0]**2 + lv[1]**2))}"/>
    <joint name="leg${i}_l" value="${sqrt(lv[0]**2 + lv[1]**2 + lv[2]**2)}"/>
  </xacro:macro>
  <xacro:if value="${gs_standalone}">
  <home>
    <joint name="platform_free" value="${vec(P.home_position.value)} 0 0 0 1"/>
    <xacro:leg_home i="1"/>
    <xacro:leg_home i="2"/>
    <xacro:leg_home i="3"/>
    <xacro:leg_home i="4"/>
    <xacro:leg_home i="5"/>
    <xacro:leg_home i="6"/>
  </home>
  </xacro:if>
</robot>
