<?xml version="1.0"?>
<!-- Building blocks of the 2R2T robots (isotropic_2r2t, uncoupled_2r2t): bodies, joints and the limbs
     they share. The including file defines P (its params), z0, r (rail_offset). z up, gravity -z.
     At q = 0 every limb is closed: the platform frame (O') at (0, 0, z0), all frames parallel to the world. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">

  <!-- a body of mass m with the box inertia of `size` about its frame origin, drawn as that box -->
  <xacro:macro name="body" params="name m size material xyz:='0 0 0'">
    <link name="${name}">
      <xacro:inertial_diag m="${m}" ixx="${m * (size[1]**2 + size[2]**2) / 12}" iyy="${m * (size[0]**2 + size[2]**2) / 12}"
                           izz="${m * (size[0]**2 + size[1]**2) / 12}"/>
      <xacro:visual_box size="${vec(size)}" material="${material}" xyz="${xyz}"/>
    </link>
  </xacro:macro>

  <!-- a 1-DOF joint; kind prismatic|revolute; active="true" gives it the actuator's effort -->
  <xacro:macro name="j1" params="name kind parent child axis xyz:='0 0 0' active:=false">
    <xacro:property name="pr" value="${kind == 'prismatic'}"/>
    <xacro:property name="lim" value="${P.prismatic_limit.value if pr else P.revolute_limit.value}"/>
    <xacro:property name="eff" value="${(P.prismatic_effort.value if pr else P.revolute_effort.value) if active else P.passive_effort.value}"/>
    <joint name="${name}" type="${kind}">
      <parent link="${parent}"/>
      <child link="${child}"/>
      <origin xyz="${xyz}" rpy="0 0 0"/>
      <axis xyz="${axis}"/>
      <limit lower="${-lim}" upper="${lim}" effort="${eff}"
             velocity="${P.prismatic_velocity.value if pr else P.revolute_velocity.value}"/>
    </joint>
  </xacro:macro>

  <xacro:macro name="slide" params="name">
    <xacro:body name="${name}" m="${P.m_slide.value}" size="${P.slide_size.value}" material="blue"/>
  </xacro:macro>
  <xacro:macro name="small" params="name">
    <xacro:body name="${name}" m="${P.m_small.value}" size="${P.small_size.value}" material="dark"/>
  </xacro:macro>
  <xacro:macro name="rotary" params="name">
    <xacro:body name="${name}" m="${P.m_rotary.value}" size="${P.rotary_size.value}" material="red"/>
  </xacro:macro>
  <xacro:macro name="weld" params="name link xyz:='0 0 0' platform_xyz:='0 0 0'">
    <loop_closure name="${name}" type="weld">
      <link1 link="${link}" xyz="${xyz}" rpy="0 0 0"/>
      <link2 link="platform" xyz="${platform_xyz}" rpy="0 0 0"/>
    </loop_closure>
  </xacro:macro>

  <!-- base and the platform chain, limb 1: P_x - P_y - U(R_x, R_y) at O'; the platform is the U's last body -->
  <xacro:macro name="base_and_limb1">
    <link name="base">
      <xacro:visual_box size="${vec([2.2 * r, 2.2 * r, 0.02])}" material="grey" xyz="0 0 -0.04"/>
    </link>
    <xacro:slide name="l1_slide_x"/>
    <xacro:j1 name="l1_px" kind="prismatic" parent="base" child="l1_slide_x" axis="1 0 0" xyz="${vec([0, -r, 0])}" active="true"/>
    <xacro:slide name="l1_slide_y"/>
    <xacro:j1 name="l1_py" kind="prismatic" parent="l1_slide_x" child="l1_slide_y" axis="0 1 0"/>
    <xacro:small name="l1_cross"/>
    <xacro:j1 name="l1_rx" kind="revolute" parent="l1_slide_y" child="l1_cross" axis="1 0 0" xyz="${vec([0, r, z0])}"/>
    <link name="platform">
      <xacro:inertial_diag m="${P.m_platform.value}" ixx="${P.m_platform.value * (P.platform_size.value[1]**2 + P.platform_size.value[2]**2) / 12}"
                           iyy="${P.m_platform.value * (P.platform_size.value[0]**2 + P.platform_size.value[2]**2) / 12}"
                           izz="${P.m_platform.value * (P.platform_size.value[0]**2 + P.platform_size.value[1]**2) / 12}"/>
      <xacro:visual_box size="${vec(P.platform_size.value)}" material="yellow" xyz="0 0 0.03"/>
    </link>
    <xacro:j1 name="l1_ry" kind="revolute" parent="l1_cross" child="platform" axis="0 1 0"/>
  </xacro:macro>

  <!-- limb 2: P_y - P_x - U(R_x, R_y) at O', its end welded to the platform (the same constraints as limb 1) -->
  <xacro:macro name="limb2">
    <xacro:slide name="l2_slide_y"/>
    <xacro:j1 name="l2_py" kind="prismatic" parent="base" child="l2_slide_y" axis="0 1 0" xyz="${vec([-r, 0, 0])}" active="true"/>
    <xacro:slide name="l2_slide_x"/>
    <xacro:j1 name="l2_px" kind="prismatic" parent="l2_slide_y" child="l2_slide_x" axis="1 0 0"/>
    <xacro:small name="l2_cross"/>
    <xacro:j1 name="l2_rx" kind="revolute" parent="l2_slide_x" child="l2_cross" axis="1 0 0" xyz="${vec([r, 0, z0])}"/>
    <xacro:small name="l2_end"/>
    <xacro:j1 name="l2_ry" kind="revolute" parent="l2_cross" child="l2_end" axis="0 1 0"/>
    <xacro:weld name="l2_weld" link="l2_end"/>
  </xacro:macro>

  <!-- limb 3: R_x (base, actuated: alpha) - P_x - P_y - P_z - R_y, its end welded to the platform (a couple) -->
  <xacro:macro name="limb3">
    <xacro:rotary name="l3_arm"/>
    <xacro:j1 name="l3_rx" kind="revolute" parent="base" child="l3_arm" axis="1 0 0" xyz="${vec([0, r, 0])}" active="true"/>
    <xacro:slide name="l3_s1"/>
    <xacro:j1 name="l3_px" kind="prismatic" parent="l3_arm" child="l3_s1" axis="1 0 0"/>
    <xacro:slide name="l3_s2"/>
    <xacro:j1 name="l3_py" kind="prismatic" parent="l3_s1" child="l3_s2" axis="0 1 0"/>
    <xacro:slide name="l3_s3"/>
    <xacro:j1 name="l3_pz" kind="prismatic" parent="l3_s2" child="l3_s3" axis="0 0 1"/>
    <xacro:small name="l3_end"/>
    <xacro:j1 name="l3_ry" kind="revolute" parent="l3_s3" child="l3_end" axis="0 1 0" xyz="${vec([0, -r, z0])}"/>
    <xacro:weld name="l3_weld" link="l3_end"/>
  </xacro:macro>
</robot>
