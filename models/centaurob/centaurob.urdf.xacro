<?xml version="1.0"?>
<robot name="centaurob" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- CENTAUROB (book ch. 4, numbers of spec 03-05 [OURS] in params.yaml): a hip on a floating joint,
       two 6-UPS legs (A and B, struts 1..6 each), each ending in a C-shaped foot. z up, gravity -z.
       Tree: ground -> hip_free (floating) -> hip;
             hip -> {leg}{i}_ux (about x, at the hip point) -> {leg}{i}_uy (about y) -> {leg}{i}_cyl
                 -> {leg}{i}_l (prismatic along the strut, value = strut length) -> {leg}{i}_rod,
                 whose frame origin is the S-joint centre; the strut points along -z of the U-joint frame;
             ground -> foot{leg}_free (floating, the foot's world pose) -> foot{leg}.
       Closures: {leg}{i}_S (rod S-joint centre on the foot point), foot{leg}_ground (the sole welded to
       the ground at a pose given at run time). Phases: double support, stance on A (the default: the robot as loaded),
       stance on B. -->
  <xacro:include filename="../common.xacro"/>
  <xacro:property name="P" value="${xacro.load_yaml('params.yaml')}" lazy_eval="false"/>
  <xacro:property name="rh" value="${P.hip_joint_radius.value}"/>
  <xacro:property name="rf" value="${P.foot_joint_radius.value}"/>
  <xacro:property name="hf" value="${P.foot_joint_height.value}"/>
  <xacro:property name="H" value="${P.hip_height.value}"/>
  <xacro:property name="ulim" value="${P.u_joint_limit.value}"/>

  <xacro:colours/>

  <link name="ground"/>
  <link name="hip">
    <xacro:inertial_tensor m="${P.m_hip.value}" I="${P.I_hip.value}"/>
    <xacro:visual_cylinder_z length="0.04" radius="${rh + 0.03}" material="grey" z0="0.0"/>
    <xacro:visual_sphere radius="0.03" material="orange"/>
  </link>
  <joint name="hip_free" type="floating">
    <parent link="ground"/>
    <child link="hip"/>
  </joint>

  <!-- a C-shaped sole drawn as boxes along the arc (k = n-1 .. 0) -->
  <xacro:macro name="arc_boxes" params="k n r0 r1 opening span material">
    <xacro:property name="ang" value="${opening + pi - span / 2 + span * (k + 0.5) / n}"/>
    <visual>
      <origin xyz="${(r0 + r1) / 2 * cos(ang)} ${(r0 + r1) / 2 * sin(ang)} ${P.sole_thickness.value / 2}" rpy="0 0 ${ang}"/>
      <geometry><box size="${r1 - r0} ${(r0 + r1) / 2 * span / n * 1.05} ${P.sole_thickness.value}"/></geometry>
      <material name="${material}"/>
    </visual>
    <xacro:if value="${k > 0}">
      <xacro:arc_boxes k="${k - 1}" n="${n}" r0="${r0}" r1="${r1}" opening="${opening}" span="${span}" material="${material}"/>
    </xacro:if>
  </xacro:macro>

  <!-- the posts (k = 5 .. 0) from the sole up to the S joints of the raised joint ring -->
  <xacro:macro name="foot_posts" params="k offset">
    <xacro:property name="ph" value="${P.legA_foot_angles.value[k] + offset}"/>
    <xacro:visual_cylinder_z length="${hf}" radius="0.012" material="dark" xy="${rf * cos(ph)} ${rf * sin(ph)}"/>
    <xacro:if value="${k > 0}">
      <xacro:foot_posts k="${k - 1}" offset="${offset}"/>
    </xacro:if>
  </xacro:macro>

  <xacro:macro name="foot" params="leg material offset">
    <xacro:property name="radii" value="${P['foot' + leg + '_radii'].value}"/>
    <link name="foot${leg}">
      <xacro:inertial_tensor m="${P.m_foot.value}" I="${P['I_foot' + leg].value}" xyz="0 0 ${P.foot_com_height.value}"/>
      <xacro:foot_posts k="5" offset="${offset}"/>
      <xacro:arc_boxes k="17" n="18" r0="${radii[0]}" r1="${radii[1]}" opening="${P['foot' + leg + '_opening'].value}"
                       span="${P['foot' + leg + '_span'].value}" material="${material}"/>
    </link>
    <joint name="foot${leg}_free" type="floating">
      <parent link="ground"/>
      <child link="foot${leg}"/>
    </joint>
    <loop_closure name="foot${leg}_ground" type="weld" pose="runtime">
      <link1 link="foot${leg}" xyz="0 0 0" rpy="0 0 0"/>
      <link2 link="world" xyz="0 0 0" rpy="0 0 0"/>
    </loop_closure>
  </xacro:macro>

  <xacro:foot leg="A" material="blue" offset="0.0"/>
  <xacro:foot leg="B" material="yellow" offset="${P.legB_yaw_offset.value}"/>

  <!-- strut i of a leg: hip point at angle th (hip frame), foot point at angle ph (foot frame) -->
  <xacro:macro name="strut" params="leg i th ph">
    <xacro:property name="hp" value="${[rh * cos(th), rh * sin(th), 0.0]}"/>
    <xacro:property name="fp" value="${[rf * cos(ph), rf * sin(ph), hf]}"/>
    <link name="${leg}${i}_cross"/>
    <joint name="${leg}${i}_ux" type="revolute">
      <parent link="hip"/>
      <child link="${leg}${i}_cross"/>
      <origin xyz="${vec(hp)}" rpy="0 0 0"/>
      <axis xyz="1 0 0"/>
      <limit lower="${-ulim}" upper="${ulim}" effort="${P.passive_effort.value}" velocity="${P.passive_velocity.value}"/>
    </joint>
    <link name="${leg}${i}_cyl">
      <xacro:inertial_tensor m="${P.m_cylinder.value}" I="${P.I_cylinder.value}" xyz="0 0 ${-P.l_cylinder.value / 2}"/>
      <xacro:visual_cylinder_z length="${P.l_cylinder.value}" radius="0.025" material="blue" z0="${-P.l_cylinder.value}"/>
      <xacro:visual_sphere radius="0.03" material="dark"/>
    </link>
    <joint name="${leg}${i}_uy" type="revolute">
      <parent link="${leg}${i}_cross"/>
      <child link="${leg}${i}_cyl"/>
      <axis xyz="0 1 0"/>
      <limit lower="${-ulim}" upper="${ulim}" effort="${P.passive_effort.value}" velocity="${P.passive_velocity.value}"/>
    </joint>
    <link name="${leg}${i}_rod">
      <xacro:inertial_tensor m="${P.m_rod.value}" I="${P.I_rod.value}" xyz="0 0 ${P.l_rod.value / 2}"/>
      <xacro:visual_cylinder_z length="${P.l_rod.value}" radius="0.015" material="grey" z0="0.0"/>
      <xacro:visual_sphere radius="0.02" material="orange"/>
    </link>
    <joint name="${leg}${i}_l" type="prismatic">
      <parent link="${leg}${i}_cyl"/>
      <child link="${leg}${i}_rod"/>
      <axis xyz="0 0 -1"/>
      <limit lower="${P.strut_length_min.value}" upper="${P.strut_length_max.value}"
             effort="${P.strut_force_max.value}" velocity="${P.strut_speed_max.value}"/>
    </joint>
    <loop_closure name="${leg}${i}_S" type="spherical">
      <link1 link="${leg}${i}_rod" xyz="0 0 0" rpy="0 0 0"/>
      <link2 link="foot${leg}" xyz="${vec(fp)}" rpy="0 0 0"/>
    </loop_closure>
  </xacro:macro>

  <xacro:macro name="leg" params="leg offset">
    <xacro:strut leg="${leg}" i="1" th="${P.legA_hip_angles.value[0] + offset}" ph="${P.legA_foot_angles.value[0] + offset}"/>
    <xacro:strut leg="${leg}" i="2" th="${P.legA_hip_angles.value[1] + offset}" ph="${P.legA_foot_angles.value[1] + offset}"/>
    <xacro:strut leg="${leg}" i="3" th="${P.legA_hip_angles.value[2] + offset}" ph="${P.legA_foot_angles.value[2] + offset}"/>
    <xacro:strut leg="${leg}" i="4" th="${P.legA_hip_angles.value[3] + offset}" ph="${P.legA_foot_angles.value[3] + offset}"/>
    <xacro:strut leg="${leg}" i="5" th="${P.legA_hip_angles.value[4] + offset}" ph="${P.legA_foot_angles.value[4] + offset}"/>
    <xacro:strut leg="${leg}" i="6" th="${P.legA_hip_angles.value[5] + offset}" ph="${P.legA_foot_angles.value[5] + offset}"/>
    <xacro:actuator name="${leg}1" joint="${leg}1_l"/>
    <xacro:actuator name="${leg}2" joint="${leg}2_l"/>
    <xacro:actuator name="${leg}3" joint="${leg}3_l"/>
    <xacro:actuator name="${leg}4" joint="${leg}4_l"/>
    <xacro:actuator name="${leg}5" joint="${leg}5_l"/>
    <xacro:actuator name="${leg}6" joint="${leg}6_l"/>
  </xacro:macro>

  <xacro:leg leg="A" offset="0.0"/>
  <xacro:leg leg="B" offset="${P.legB_yaw_offset.value}"/>

  <task link="hip" coordinates="x y z roll pitch yaw"/>

  <xacro:property name="struts" value="A1_S A2_S A3_S A4_S A5_S A6_S B1_S B2_S B3_S B4_S B5_S B6_S"/>
  <phase name="double" closures="${struts} footA_ground footB_ground"/>
  <phase name="stance_A" closures="${struts} footA_ground" default="true"/>
  <phase name="stance_B" closures="${struts} footB_ground"/>

  <!-- starting guess: the nested pose (both soles at the world origin, hip H above), exact strut IK:
       the strut direction u = Rx(ux) Ry(uy) (0, 0, -1) -->
  <xacro:macro name="strut_home" params="leg i th ph">
    <xacro:property name="w" value="${[rf * cos(ph) - rh * cos(th), rf * sin(ph) - rh * sin(th), hf - H]}"/>
    <xacro:property name="n" value="${sqrt(w[0]**2 + w[1]**2 + w[2]**2)}"/>
    <joint name="${leg}${i}_ux" value="${atan2(w[1], -w[2])}"/>
    <joint name="${leg}${i}_uy" value="${asin(-w[0] / n)}"/>
    <joint name="${leg}${i}_l" value="${n}"/>
  </xacro:macro>
  <xacro:macro name="leg_home" params="leg offset">
    <xacro:strut_home leg="${leg}" i="1" th="${P.legA_hip_angles.value[0] + offset}" ph="${P.legA_foot_angles.value[0] + offset}"/>
    <xacro:strut_home leg="${leg}" i="2" th="${P.legA_hip_angles.value[1] + offset}" ph="${P.legA_foot_angles.value[1] + offset}"/>
    <xacro:strut_home leg="${leg}" i="3" th="${P.legA_hip_angles.value[2] + offset}" ph="${P.legA_foot_angles.value[2] + offset}"/>
    <xacro:strut_home leg="${leg}" i="4" th="${P.legA_hip_angles.value[3] + offset}" ph="${P.legA_foot_angles.value[3] + offset}"/>
    <xacro:strut_home leg="${leg}" i="5" th="${P.legA_hip_angles.value[4] + offset}" ph="${P.legA_foot_angles.value[4] + offset}"/>
    <xacro:strut_home leg="${leg}" i="6" th="${P.legA_hip_angles.value[5] + offset}" ph="${P.legA_foot_angles.value[5] + offset}"/>
  </xacro:macro>
  <home>
    <joint name="hip_free" value="0 0 ${H} 0 0 0 1"/>
    <joint name="footA_free" value="0 0 0 0 0 0 1"/>
    <joint name="footB_free" value="0 0 0 0 0 0 1"/>
    <xacro:leg_home leg="A" offset="0.0"/>
    <xacro:leg_home leg="B" offset="${P.legB_yaw_offset.value}"/>
  </home>
</robot>
