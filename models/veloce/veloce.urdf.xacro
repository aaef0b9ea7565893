<?xml version="1.0"?>
<robot name="veloce" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- Veloce (spec 01) with a Heli4-type articulated plate. z up, gravity -z, platform below the base (z < 0).
       Arm i (alpha_i = (i-1) pi/2): q{i} about -y of the frame at A_i = r_b u_i rotated by alpha_i, so the elbow
       is A_i + L [c a c q, s a c q, s q] (q = 0 horizontal outward, q > 0 raises the arm); arm y axis = v_i.
       Forearm i = parallelogram of bars k = a (+w/2 along v_i) and b (-w/2): U joint at the elbow
       (bar{i}{k}_u1 about y, bar{i}{k}_u2 about x), bar along local -z, tip at (0, 0, -l).
       Plate: plate_free (floating) -> plate (part A, chains 1 and 3) -> plate_h (prismatic z)
       -> plate_lower (part B, chains 2 and 4). Loops bar{i}{k}_S: bar tip on r_p u_i +- (w/2) v_i.
       Task: plate position x y z and s = (2 pi / plate_lead) h.
       Arg simplified:=true is the book's Assumption 2: massless bars, each forearm's mass lumped as point
       masses m_f/4 at the four bar ends (fixed links on the arm and on the plate part). -->
  <xacro:include filename="../common.xacro"/>
  <xacro:arg name="simplified" default="false"/>
  <xacro:property name="simplified" value="$(arg simplified)"/>
  <xacro:property name="P" value="${xacro.load_yaml('params.yaml')}" lazy_eval="false"/>
  <!-- rotor inertia of each motor [kg m^2]: params.yaml unless the arg rotor_inertia:=VALUE is given -->
  <xacro:arg name="rotor_inertia" default="from_params"/>
  <xacro:if value="${'$(arg rotor_inertia)' == 'from_params'}">
    <xacro:property name="I_r" value="${P.rotor_inertia.value}"/>
  </xacro:if>
  <xacro:unless value="${'$(arg rotor_inertia)' == 'from_params'}">
    <xacro:property name="I_r" value="$(arg rotor_inertia)"/>
  </xacro:unless>
  <xacro:property name="L" value="${P.L.value}"/>
  <xacro:property name="l" value="${P.l.value}"/>
  <xacro:property name="w" value="${P.w.value}"/>
  <xacro:property name="lim" value="${P.revolute_limit.value}"/>

  <xacro:colours/>

  <link name="base">
    <xacro:visual_cylinder_z length="${P.vis_base_thickness.value}" radius="${P.r_b.value}" material="grey" z0="${P.vis_motor_radius.value}"/>
  </link>

  <!-- plate: part A on the floating joint, part B on plate_h -->
  <link name="plate">
    <xacro:inertial_tensor m="${P.m_plate_upper.value}" I="${P.I_plate_upper.value}"/>
    <xacro:visual_box size="${2 * P.r_p.value} ${w} ${P.vis_plate_thickness.value}" material="yellow"
                      xyz="0 0 ${P.vis_plate_thickness.value / 2}"/>
  </link>
  <joint name="plate_free" type="floating">
    <parent link="base"/>
    <child link="plate"/>
  </joint>
  <link name="plate_lower">
    <xacro:inertial_tensor m="${P.m_plate_lower.value}" I="${P.I_plate_lower.value}"/>
    <xacro:visual_box size="${w} ${2 * P.r_p.value} ${P.vis_plate_thickness.value}" material="orange"
                      xyz="0 0 ${-P.vis_plate_thickness.value / 2}"/>
  </link>
  <joint name="plate_h" type="prismatic">
    <parent link="plate"/>
    <child link="plate_lower"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="${-P.plate_h_limit.value}" upper="${P.plate_h_limit.value}"
           effort="${P.passive_effort.value}" velocity="${P.passive_velocity.value}"/>
  </joint>

  <!-- a point mass m on a fixed child link `name` of `parent` at xyz (simplified model only) -->
  <xacro:macro name="point_mass" params="name parent xyz m">
    <link name="${name}">
      <xacro:inertial_diag m="${m}" ixx="0" iyy="0" izz="0"/>
      <xacro:visual_sphere radius="${P.vis_point_mass_radius.value}" material="black"/>
    </link>
    <joint name="${name}_joint" type="fixed">
      <parent link="${parent}"/>
      <child link="${name}"/>
      <origin xyz="${xyz}" rpy="0 0 0"/>
    </joint>
  </xacro:macro>

  <!-- bar k (sign sg = +1 for a, -1 for b) of forearm i, closing on plate part `part` -->
  <xacro:macro name="bar" params="i k sg alpha part">
    <xacro:property name="b" value="bar${i}${k}"/>
    <xacro:property name="elbow" value="${vec([L, sg * w / 2, 0])}"/>
    <xacro:property name="tip" value="${vec([P.r_p.value * cos(alpha) - sg * w / 2 * sin(alpha),
                                             P.r_p.value * sin(alpha) + sg * w / 2 * cos(alpha), 0])}"/>
    <link name="${b}_cross"/>
    <joint name="${b}_u1" type="revolute">
      <parent link="arm${i}"/>
      <child link="${b}_cross"/>
      <origin xyz="${elbow}" rpy="0 0 0"/>
      <axis xyz="0 1 0"/>
      <limit lower="${-lim}" upper="${lim}" effort="${P.passive_effort.value}" velocity="${P.passive_velocity.value}"/>
    </joint>
    <link name="${b}">
      <xacro:unless value="${simplified}">
        <xacro:property name="mb" value="${P.m_f.value / 2}"/>
        <xacro:inertial_diag m="${mb}" ixx="${mb * l**2 / 12}" iyy="${mb * l**2 / 12}"
                             izz="${P.bar_axial_inertia.value}" xyz="0 0 ${-l / 2}"/>
      </xacro:unless>
      <xacro:visual_cylinder_z length="${l}" radius="${P.vis_bar_radius.value}" material="dark" z0="${-l}"/>
    </link>
    <joint name="${b}_u2" type="revolute">
      <parent link="${b}_cross"/>
      <child link="${b}"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="1 0 0"/>
      <limit lower="${-lim}" upper="${lim}" effort="${P.passive_effort.value}" velocity="${P.passive_velocity.value}"/>
    </joint>
    <xacro:if value="${simplified}">
      <xacro:point_mass name="${b}_elbow_mass" parent="arm${i}" xyz="${elbow}" m="${P.m_f.value / 4}"/>
      <xacro:point_mass name="${b}_plate_mass" parent="${part}" xyz="${tip}" m="${P.m_f.value / 4}"/>
    </xacro:if>
    <loop_closure name="${b}_S" type="spherical">
      <link1 link="${b}" xyz="0 0 ${-l}" rpy="0 0 0"/>
      <link2 link="${part}" xyz="${tip}" rpy="0 0 0"/>
    </loop_closure>
  </xacro:macro>

  <!-- chain i: actuated rear arm, then the parallelogram forearm closing on plate part `part` -->
  <xacro:macro name="chain" params="i part">
    <xacro:property name="alpha" value="${(i - 1) * pi / 2}"/>
    <link name="arm${i}">
      <!-- the rear arm as a uniform rod, plus the motor's rotor: a disc about the joint axis (y), I_r axial
           and I_r / 2 transverse; its mass sits on the fixed axis and is carried by the base -->
      <xacro:inertial_diag m="${P.m_a.value}" ixx="${P.arm_axial_inertia.value + I_r / 2}"
                           iyy="${P.m_a.value * L**2 / 12 + I_r}" izz="${P.m_a.value * L**2 / 12 + I_r / 2}"
                           xyz="${L / 2} 0 0"/>
      <xacro:visual_cylinder_x length="${L}" radius="${P.vis_arm_radius.value}" material="red"/>
      <xacro:visual_cylinder_y length="${P.vis_motor_length.value}" radius="${P.vis_motor_radius.value}" material="grey"/>
      <xacro:visual_cylinder_y length="${w}" radius="${P.vis_arm_radius.value}" material="red" xyz="${L} 0 0"/>
    </link>
    <joint name="q${i}" type="revolute">
      <parent link="base"/>
      <child link="arm${i}"/>
      <origin xyz="${vec([P.r_b.value * cos(alpha), P.r_b.value * sin(alpha), 0])}" rpy="0 0 ${alpha}"/>
      <axis xyz="0 -1 0"/>
      <limit lower="${-lim}" upper="${lim}" effort="${P.actuator_effort.value}" velocity="${P.actuator_velocity.value}"/>
    </joint>
    <xacro:bar i="${i}" k="a" sg="1" alpha="${alpha}" part="${part}"/>
    <xacro:bar i="${i}" k="b" sg="-1" alpha="${alpha}" part="${part}"/>
  </xacro:macro>

  <xacro:chain i="1" part="plate"/>
  <xacro:chain i="2" part="plate_lower"/>
  <xacro:chain i="3" part="plate"/>
  <xacro:chain i="4" part="plate_lower"/>

  <xacro:actuator name="q1" joint="q1"/>
  <xacro:actuator name="q2" joint="q2"/>
  <xacro:actuator name="q3" joint="q3"/>
  <xacro:actuator name="q4" joint="q4"/>

  <task link="plate" coordinates="x y z">
    <joint_coordinate name="s" joint="plate_h" scale="${2 * pi / P.plate_lead.value}"/>
  </task>

  <!-- starting guess: the symmetric pose with all arms at home_q -->
  <home>
    <xacro:delta_home n="4" platform_joint="plate_free" rb="${P.r_b.value}" rp="${P.r_p.value}" L="${L}" l="${l}"
                      q0="${P.home_q.value}"/>
  </home>
</robot>
