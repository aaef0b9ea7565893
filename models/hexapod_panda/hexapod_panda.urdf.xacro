<?xml version="1.0"?>
<robot name="hexapod_panda" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- A macro-mini manipulator: the Franka Emika Panda arm of example-robot-data mounted on the
       Gough-Stewart platform of models/gough_stewart (the Tsai benchmark, unchanged).
       Neither robot is copied here: the hexapod is this repository's xacro, the arm is the installed
       example-robot-data's panda.urdf (its meshes as package://example-robot-data/... URIs), the folder
       passed by the registry as the xacro argument example_robot_data (robot.yaml `packages`).
       Tree: the hexapod's (base, six U-P legs, floating platform; six spherical closures), then
       platform -> arm_mount (fixed, params.yaml mount_xyz) -> panda_link0 ... panda_hand -> fingers.
       Actuated, in order: leg1_l .. leg6_l, panda_joint1 .. panda_joint7, panda_finger_joint1, _joint2
       (15: Pinocchio 4.1's constraint algorithms do not support the URDF's finger <mimic> in a
       closed-chain robot, so <independent_mimic> makes finger_joint2 a joint of its own; both are held still).
       Task: the tool frame panda_hand_tcp, x y z roll pitch yaw (world frame). -->
  <xacro:arg name="example_robot_data" default=""/>
  <xacro:property name="H" value="${xacro.load_yaml('params.yaml')}" lazy_eval="false"/>

  <xacro:property name="gs_standalone" value="false"/>
  <xacro:include filename="../gough_stewart/gough_stewart.urdf.xacro"/>
  <xacro:include filename="$(arg example_robot_data)/robots/panda_description/urdf/panda.urdf"/>

  <joint name="arm_mount" type="fixed">
    <parent link="platform"/>
    <child link="panda_link0"/>
    <origin xyz="${vec(H.mount_xyz.value)}" rpy="${vec(H.mount_rpy.value)}"/>
  </joint>

  <xacro:actuator name="panda_joint1" joint="panda_joint1"/>
  <xacro:actuator name="panda_joint2" joint="panda_joint2"/>
  <xacro:actuator name="panda_joint3" joint="panda_joint3"/>
  <xacro:actuator name="panda_joint4" joint="panda_joint4"/>
  <xacro:actuator name="panda_joint5" joint="panda_joint5"/>
  <xacro:actuator name="panda_joint6" joint="panda_joint6"/>
  <xacro:actuator name="panda_joint7" joint="panda_joint7"/>
  <xacro:actuator name="panda_finger_joint1" joint="panda_finger_joint1"/>
  <xacro:actuator name="panda_finger_joint2" joint="panda_finger_joint2"/>

  <independent_mimic joints="panda_finger_joint2"/>

  <task link="panda_hand_tcp" coordinates="x y z roll pitch yaw"/>

  <home>
    <joint name="platform_free" value="${vec(P.home_position.value)} 0 0 0 1"/>
    <xacro:leg_home i="1"/>
    <xacro:leg_home i="2"/>
    <xacro:leg_home i="3"/>
    <xacro:leg_home i="4"/>
    <xacro:leg_home i="5"/>
    <xacro:leg_home i="6"/>
    <xacro:macro name="arm_home" params="k">
      <joint name="panda_joint${k}" value="${H.arm_home.value[k - 1]}"/>
      <xacro:if value="${k &lt; 7}"><xacro:arm_home k="${k + 1}"/></xacro:if>
    </xacro:macro>
    <xacro:arm_home k="1"/>
    <joint name="panda_finger_joint1" value="${H.finger_home.value}"/>
    <joint name="panda_finger_joint2" value="${H.finger_home.value}"/>
  </home>
</robot>
