<?xml version="1.0"?>
<robot name="isotropic_2r2t" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- Fully-isotropic 2R2T parallel robot: xdot = I4 qdot_a with x = (x, y, alpha, beta), O' = (x, y, z0),
       R = Rx(alpha) Ry(beta). Limbs 1-3 in limbs_2r2t.xacro; limb 4: R_x (base, passive) - R_y (actuated:
       beta, motor on the R_x link) - P_x - P_y - P_z, its last slide welded to the platform.
       Tree: the platform ends limb 1; limbs 2-4 close on it by welds (4 of the 18 weld rows are redundant).
       Actuated: l1_px (x), l2_py (y), l3_rx (alpha), l4_ry (beta). Task: O' x y, then limb 1's U angles,
       which are alpha and beta (the platform is the U's last body). -->
  <xacro:include filename="../common.xacro"/>
  <xacro:include filename="limbs_2r2t.xacro"/>
  <xacro:property name="P" value="${xacro.load_yaml('params.yaml')}" lazy_eval="false"/>
  <xacro:property name="z0" value="${P.z0.value}"/>
  <xacro:property name="r" value="${P.rail_offset.value}"/>

  <xacro:colours/>
  <xacro:base_and_limb1/>
  <xacro:limb2/>
  <xacro:limb3/>

  <xacro:rotary name="l4_yoke"/>
  <xacro:j1 name="l4_rx" kind="revolute" parent="base" child="l4_yoke" axis="1 0 0" xyz="${vec([r, 0, 0])}"/>
  <xacro:rotary name="l4_arm"/>
  <xacro:j1 name="l4_ry" kind="revolute" parent="l4_yoke" child="l4_arm" axis="0 1 0" active="true"/>
  <xacro:slide name="l4_s1"/>
  <xacro:j1 name="l4_px" kind="prismatic" parent="l4_arm" child="l4_s1" axis="1 0 0"/>
  <xacro:slide name="l4_s2"/>
  <xacro:j1 name="l4_py" kind="prismatic" parent="l4_s1" child="l4_s2" axis="0 1 0"/>
  <xacro:slide name="l4_s3"/>
  <xacro:j1 name="l4_pz" kind="prismatic" parent="l4_s2" child="l4_s3" axis="0 0 1"/>
  <xacro:weld name="l4_weld" link="l4_s3" xyz="${vec([-r, 0, z0])}"/>

  <xacro:actuator name="x" joint="l1_px"/>
  <xacro:actuator name="y" joint="l2_py"/>
  <xacro:actuator name="alpha" joint="l3_rx"/>
  <xacro:actuator name="beta" joint="l4_ry"/>

  <task link="platform" coordinates="x y">
    <joint_coordinate name="alpha" joint="l1_rx" scale="1"/>
    <joint_coordinate name="beta" joint="l1_ry" scale="1"/>
  </task>
</robot>
