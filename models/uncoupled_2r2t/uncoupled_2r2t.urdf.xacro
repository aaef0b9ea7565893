<?xml version="1.0"?>
<robot name="uncoupled_2r2t" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- Uncoupled 2R2T parallel robot, every motor on the base: the isotropic robot's limbs 1-3
       (../isotropic_2r2t/limbs_2r2t.xacro) and limb 4 P_z (actuated) - P_x - P_y - U(R_x, R_y) whose U centre
       is the platform point O' - d4 x' (x' the platform's x axis). Its slide height is q4 = d4 sin(beta) cos(alpha):
       J is lower triangular, not constant (step 1 of the method). Actuated: l1_px (x), l2_py (y), l3_rx (alpha),
       l4_pz (-> beta). Task: O' x y, then limb 1's U angles (alpha, beta). -->
  <xacro:include filename="../common.xacro"/>
  <xacro:include filename="../isotropic_2r2t/limbs_2r2t.xacro"/>
  <xacro:property name="P" value="${xacro.load_yaml('params.yaml')}" lazy_eval="false"/>
  <xacro:property name="z0" value="${P.z0.value}"/>
  <xacro:property name="r" value="${P.rail_offset.value}"/>
  <xacro:property name="d4" value="${P.d4.value}"/>

  <xacro:colours/>
  <xacro:base_and_limb1/>
  <xacro:limb2/>
  <xacro:limb3/>

  <xacro:slide name="l4_s1"/>
  <xacro:j1 name="l4_pz" kind="prismatic" parent="base" child="l4_s1" axis="0 0 1" xyz="${vec([r, 0, 0])}" active="true"/>
  <xacro:slide name="l4_s2"/>
  <xacro:j1 name="l4_px" kind="prismatic" parent="l4_s1" child="l4_s2" axis="1 0 0"/>
  <xacro:slide name="l4_s3"/>
  <xacro:j1 name="l4_py" kind="prismatic" parent="l4_s2" child="l4_s3" axis="0 1 0"/>
  <xacro:small name="l4_cross"/>
  <xacro:j1 name="l4_rx" kind="revolute" parent="l4_s3" child="l4_cross" axis="1 0 0" xyz="${vec([-r - d4, 0, z0])}"/>
  <xacro:small name="l4_end"/>
  <xacro:j1 name="l4_ry" kind="revolute" parent="l4_cross" child="l4_end" axis="0 1 0"/>
  <xacro:weld name="l4_weld" link="l4_end" platform_xyz="${vec([-d4, 0, 0])}"/>

  <xacro:actuator name="x" joint="l1_px"/>
  <xacro:actuator name="y" joint="l2_py"/>
  <xacro:actuator name="alpha" joint="l3_rx"/>
  <xacro:actuator name="beta" joint="l4_pz"/>

  <task link="platform" coordinates="x y">
    <joint_coordinate name="alpha" joint="l1_rx" scale="1"/>
    <joint_coordinate name="beta" joint="l1_ry" scale="1"/>
  </task>
</robot>
