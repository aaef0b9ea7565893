<?xml version="1.0"?>
<robot name="wide_open" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- The 3-legged Wide-Open 6-DOF parallel robot (3-RRPS; book chapter 5, spec 03-05). z up, gravity -z.
       Legs i = 1..3 at angle alpha_i on a base semicircle (B_i) and a platform semicircle (P_i); the half
       y < 0 stays open for the patient's leg.
       Tree: base -> leg{i}_azimuth (actuated, about z at B_i; 0 = the leg pointing at the centre)
             -> leg{i}_stage -> leg{i}_elevation (passive, about -y: raises the leg's local x)
             -> leg{i}_cyl -> leg{i}_d (actuated prismatic along the leg) -> leg{i}_rod, whose frame
             origin is the S-joint centre;
             base -> platform_free (floating) -> platform (frame = the semicircles' centre = CM).
       Loops: leg{i}_S, the rod's S-joint centre on the platform point P_i (3-D point closures).
       Actuated, in this order: leg1_azimuth, leg1_d, leg2_azimuth, leg2_d, leg3_azimuth, leg3_d. -->
  <xacro:include filename="../common.xacro"/>
  <xacro:property name="P" value="${xacro.load_yaml('params.yaml')}" lazy_eval="false"/>
  <xacro:property name="rb" value="${P.base_radius.value}"/>
  <xacro:property name="rp" value="${P.platform_radius.value}"/>
  <xacro:property name="h0" value="${P.home_height.value}"/>
  <xacro:property name="ang" value="${P.leg_angles.value}"/>
  <xacro:property name="jr" value="${P.vis_joint_radius.value}"/>
  <xacro:property name="rw" value="${P.vis_ring_width.value}"/>

  <xacro:colours/>

  <!-- a flat bar between two points of the plane z = z0 of a link (the half rings, drawn as chords) -->
  <xacro:macro name="chord" params="a b r z0 material">
    <xacro:property name="dx" value="${r * (cos(b) - cos(a))}"/>
    <xacro:property name="dy" value="${r * (sin(b) - sin(a))}"/>
    <visual>
      <origin xyz="${r * (cos(a) + cos(b)) / 2} ${r * (sin(a) + sin(b)) / 2} ${z0}" rpy="0 0 ${atan2(dy, dx)}"/>
      <geometry><box size="${sqrt(dx**2 + dy**2)} ${rw} ${rw / 2}"/></geometry>
      <material name="${material}"/>
    </visual>
  </xacro:macro>

  <link name="base">
    <xacro:chord a="${ang[0]}" b="${ang[1]}" r="${rb}" z0="${-jr - rw / 4}" material="grey"/>
    <xacro:chord a="${ang[1]}" b="${ang[2]}" r="${rb}" z0="${-jr - rw / 4}" material="grey"/>
  </link>

  <link name="platform">
    <xacro:inertial_tensor m="${P.m_platform.value}" I="${P.I_platform.value}"/>
    <xacro:chord a="${ang[0]}" b="${ang[1]}" r="${rp}" z0="0" material="yellow"/>
    <xacro:chord a="${ang[1]}" b="${ang[2]}" r="${rp}" z0="0" material="yellow"/>
    <xacro:visual_sphere radius="${jr / 2}" material="red"/>
  </link>
  <joint name="platform_free" type="floating">
    <parent link="base"/>
    <child link="platform"/>
  </joint>

  <xacro:macro name="leg" params="i">
    <xacro:property name="a" value="${ang[i - 1]}"/>

    <link name="leg${i}_stage">
      <xacro:inertial_tensor m="${P.m_stage.value}" I="${P.I_stage.value}"/>
      <xacro:visual_cylinder_z length="${jr}" radius="${2 * jr}" material="dark" z0="${-jr}"/>
    </link>
    <joint name="leg${i}_azimuth" type="revolute">
      <parent link="base"/>
      <child link="leg${i}_stage"/>
      <origin xyz="${rb * cos(a)} ${rb * sin(a)} 0" rpy="0 0 ${a + pi}"/>
      <axis xyz="0 0 1"/>
      <limit lower="${-P.azimuth_range.value}" upper="${P.azimuth_range.value}"
             effort="${P.azimuth_torque.value}" velocity="${P.azimuth_velocity.value}"/>
    </joint>

    <link name="leg${i}_cyl">
      <xacro:inertial_tensor m="${P.m_cylinder.value}" I="${P.I_cylinder.value}" xyz="${P.l_cylinder.value / 2} 0 0"/>
      <xacro:visual_cylinder_x length="${P.l_cylinder.value}" radius="${P.vis_cylinder_radius.value}" material="blue"/>
      <xacro:visual_sphere radius="${jr}" material="dark"/>
    </link>
    <joint name="leg${i}_elevation" type="revolute">
      <parent link="leg${i}_stage"/>
      <child link="leg${i}_cyl"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="0 -1 0"/>
      <limit lower="${P.elevation_min.value}" upper="${P.elevation_max.value}"
             effort="${P.passive_effort.value}" velocity="${P.passive_velocity.value}"/>
    </joint>

    <link name="leg${i}_rod">
      <xacro:inertial_tensor m="${P.m_rod.value}" I="${P.I_rod.value}" xyz="${-P.l_rod.value / 2} 0 0"/>
      <xacro:visual_cylinder_x length="${P.l_rod.value}" radius="${P.vis_rod_radius.value}" material="grey"
                               x0="${-P.l_rod.value}"/>
      <xacro:visual_sphere radius="${jr}" material="orange"/>
    </link>
    <joint name="leg${i}_d" type="prismatic">
      <parent link="leg${i}_cyl"/>
      <child link="leg${i}_rod"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="1 0 0"/>
      <limit lower="${P.stroke_min.value}" upper="${P.stroke_max.value}"
             effort="${P.prismatic_force.value}" velocity="${P.prismatic_velocity.value}"/>
    </joint>

    <loop_closure name="leg${i}_S" type="spherical">
      <link1 link="leg${i}_rod" xyz="0 0 0" rpy="0 0 0"/>
      <link2 link="platform" xyz="${vec([rp * cos(a), rp * sin(a), 0.0])}" rpy="0 0 0"/>
    </loop_closure>
  </xacro:macro>

  <xacro:leg i="1"/>
  <xacro:leg i="2"/>
  <xacro:leg i="3"/>

  <xacro:actuator name="leg1_azimuth" joint="leg1_azimuth"/>
  <xacro:actuator name="leg1_d" joint="leg1_d"/>
  <xacro:actuator name="leg2_azimuth" joint="leg2_azimuth"/>
  <xacro:actuator name="leg2_d" joint="leg2_d"/>
  <xacro:actuator name="leg3_azimuth" joint="leg3_azimuth"/>
  <xacro:actuator name="leg3_d" joint="leg3_d"/>

  <task link="platform" coordinates="x y z roll pitch yaw"/>

  <!-- starting guess: the home pose (platform centred at h0, R = I), each leg pointing at its point -->
  <xacro:macro name="leg_home" params="i">
    <joint name="leg${i}_elevation" value="${atan2(h0, rb - rp)}"/>
    <joint name="leg${i}_d" value="${sqrt(h0**2 + (rb - rp)**2)}"/>
  </xacro:macro>
  <home>
    <joint name="platform_free" value="0 0 ${h0} 0 0 0 1"/>
    <xacro:leg_home i="1"/>
    <xacro:leg_home i="2"/>
    <xacro:leg_home i="3"/>
  </home>
</robot>
