<?xml version="1.0"?>
<robot name="delta" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- 3-arm Delta with parallelogram forearms. z up, gravity -z, platform below the base.
       Arm i (phi_i = 2 pi (i-1)/3): q{i} about -y of the frame at R u_i rotated by phi_i, so the elbow is
       R u_i + L [c phi c q, s phi c q, s q] (q > 0 raises the arm); arm y axis = v_i.
       Forearm i = bars k = a (+w along v_i) and b (-w), each on a U joint at the elbow (bar{i}{k}_u1 about y,
       bar{i}{k}_u2 about x), along local -z, tip at (0, 0, -l).
       Platform on platform_free (floating). Loops bar{i}{k}_S: bar tip on r u_i +- w v_i.
       Actuated: q1 q2 q3. Task: platform position. -->
  <xacro:include filename="../common.xacro"/>
  <xacro:property name="P" value="${xacro.load_yaml('params.yaml')}" lazy_eval="false"/>
  <xacro:property name="L" value="${P.L.value}"/>
  <xacro:property name="l" value="${P.l.value}"/>
  <xacro:property name="w" value="${P.w.value}"/>
  <xacro:property name="lim" value="${P.revolute_limit.value}"/>

  <xacro:colours/>

  <link name="base">
    <xacro:visual_cylinder_z length="${P.vis_base_thickness.value}" radius="${P.R.value}" material="grey" z0="${P.vis_motor_radius.value}"/>
  </link>

  <link name="platform">
    <xacro:inertial_tensor m="${P.m_platform.value}" I="${P.I_platform.value}"/>
    <xacro:visual_cylinder_z length="${P.vis_platform_thickness.value}" radius="${P.r.value}" material="yellow"
                             z0="${-P.vis_platform_thickness.value / 2}"/>
  </link>
  <joint name="platform_free" type="floating">
    <parent link="base"/>
    <child link="platform"/>
  </joint>

  <!-- bar k (sign sg = +1 for a, -1 for b) of forearm i -->
  <xacro:macro name="bar" params="i k sg phi">
    <xacro:property name="b" value="bar${i}${k}"/>
    <link name="${b}_cross"/>
    <joint name="${b}_u1" type="revolute">
      <parent link="arm${i}"/>
      <child link="${b}_cross"/>
      <origin xyz="${vec([L, sg * w, 0])}" rpy="0 0 0"/>
      <axis xyz="0 1 0"/>
      <limit lower="${-lim}" upper="${lim}" effort="${P.passive_effort.value}" velocity="${P.passive_velocity.value}"/>
    </joint>
    <link name="${b}">
      <xacro:inertial_diag m="${P.m_bar.value}" ixx="${P.m_bar.value * l**2 / 12}" iyy="${P.m_bar.value * l**2 / 12}"
                           izz="${P.bar_axial_inertia.value}" xyz="0 0 ${-l / 2}"/>
      <xacro:visual_cylinder_z length="${l}" radius="${P.vis_bar_radius.value}" material="dark" z0="${-l}"/>
    </link>
    <joint name="${b}_u2" type="revolute">
      <parent link="${b}_cross"/>
      <child link="${b}"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="1 0 0"/>
      <limit lower="${-lim}" upper="${lim}" effort="${P.passive_effort.value}" velocity="${P.passive_velocity.value}"/>
    </joint>
    <loop_closure name="${b}_S" type="spherical">
      <link1 link="${b}" xyz="0 0 ${-l}" rpy="0 0 0"/>
      <link2 link="platform" xyz="${vec([P.r.value * cos(phi) - sg * w * sin(phi),
                                         P.r.value * sin(phi) + sg * w * cos(phi), 0])}" rpy="0 0 0"/>
    </loop_closure>
  </xacro:macro>

  <!-- chain i: actuated upper arm, then the parallelogram forearm -->
  <xacro:macro name="chain" params="i">
    <xacro:property name="phi" value="${2 * pi * (i - 1) / 3}"/>
    <link name="arm${i}">
      <xacro:inertial_diag m="${P.m_arm.value}" ixx="${P.arm_axial_inertia.value}" iyy="${P.m_arm.value * L**2 / 12}"
                           izz="${P.m_arm.value * L**2 / 12}" xyz="${L / 2} 0 0"/>
      <xacro:visual_cylinder_x length="${L}" radius="${P.vis_arm_radius.value}" material="red"/>
      <xacro:visual_cylinder_y length="${P.vis_motor_length.value}" radius="${P.vis_motor_radius.value}" material="grey"/>
      <xacro:visual_cylinder_y length="${2 * w}" radius="${P.vis_arm_radius.value}" material="red" xyz="${L} 0 0"/>
    </link>
    <joint name="q${i}" type="revolute">
      <parent link="base"/>
      <child link="arm${i}"/>
      <origin xyz="${vec([P.R.value * cos(phi), P.R.value * sin(phi), 0])}" rpy="0 0 ${phi}"/>
      <axis xyz="0 -1 0"/>
      <limit lower="${-lim}" upper="${lim}" effort="${P.actuator_effort.value}" velocity="${P.actuator_velocity.value}"/>
    </joint>
    <xacro:bar i="${i}" k="a" sg="1" phi="${phi}"/>
    <xacro:bar i="${i}" k="b" sg="-1" phi="${phi}"/>
  </xacro:macro>

  <xacro:chain i="1"/>
  <xacro:chain i="2"/>
  <xacro:chain i="3"/>

  <xacro:actuator name="q1" joint="q1"/>
  <xacro:actuator name="q2" joint="q2"/>
  <xacro:actuator name="q3" joint="q3"/>

  <task link="platform" coordinates="x y z"/>

  <!-- starting guess: the symmetric pose with all arms at home_q -->
  <home>
    <xacro:delta_home n="3" platform_joint="platform_free" rb="${P.R.value}" rp="${P.r.value}" L="${L}" l="${l}"
                      q0="${P.home_q.value}"/>
  </home>
</robot>
