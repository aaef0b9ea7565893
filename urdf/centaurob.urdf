<?xml version="1.0" ?>
<!-- Generated from models/centaurob/centaurob.urdf.xacro by `parallel-dyn build-urdf`. Do not edit. -->
<robot name="centaurob">
  <material name="grey">
    <color rgba="0.6 0.6 0.6 1"/>
  </material>
  <material name="dark">
    <color rgba="0.2 0.2 0.2 1"/>
  </material>
  <material name="red">
    <color rgba="0.8 0.2 0.2 1"/>
  </material>
  <material name="blue">
    <color rgba="0.2 0.4 0.8 1"/>
  </material>
  <material name="yellow">
    <color rgba="0.9 0.8 0.2 1"/>
  </material>
  <material name="orange">
    <color rgba="0.9 0.5 0.1 1"/>
  </material>
  <material name="black">
    <color rgba="0.05 0.05 0.05 1"/>
  </material>
  <link name="ground"/>
  <link name="hip">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="22.0"/>
      <inertia ixx="0.6" ixy="0.0" ixz="0.0" iyy="0.4" iyz="0.0" izz="0.9"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.02"/>
      <geometry>
        <cylinder length="0.04" radius="0.21"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="hip_free" type="floating">
    <parent link="ground"/>
    <child link="hip"/>
  </joint>
  <link name="footA">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.08"/>
      <mass value="2.0"/>
      <inertia ixx="0.008" ixy="0.0" ixz="0.0" iyy="0.008" iyz="0.0" izz="0.016"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0.042098811930598286 -0.13352037310475176 0.095"/>
      <geometry>
        <cylinder length="0.19" radius="0.012"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.13668144099679067 -0.030301545951334476 0.095"/>
      <geometry>
        <cylinder length="0.19" radius="0.012"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.1366814409967907 0.030301545951334385 0.095"/>
      <geometry>
        <cylinder length="0.19" radius="0.012"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.04209881193059823 0.1335203731047518 0.095"/>
      <geometry>
        <cylinder length="0.19" radius="0.012"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0945826290661924 0.10321882715341742 0.095"/>
      <geometry>
        <cylinder length="0.19" radius="0.012"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.0945826290661924 -0.10321882715341742 0.095"/>
      <geometry>
        <cylinder length="0.19" radius="0.012"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin rpy="0 0 4.954795820939458" xyz="0.030004973913625707 -0.12134538120770251 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 4.741477801251262" xyz="0.0036355898428889724 -0.12494711876027507 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 4.528159781563065" xyz="-0.022898603817290922 -0.12288471810285748 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 4.31484176187487" xyz="-0.04839475147750009 -0.1152516725667398 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 4.101523742186675" xyz="-0.07169705454388071 -0.10239400553612402 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 3.8882057224984785" xyz="-0.09174916640765442 -0.08489458441797414 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 3.674887702810283" xyz="-0.10764207904906421 -0.06354669793148195 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 3.461569683122087" xyz="-0.11865533044662925 -0.039318094518951685 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 3.2482516634338907" xyz="-0.12428966476575232 -0.013307112099058476 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 3.0349336437456955" xyz="-0.1242896647657523 0.013307112099058507 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 2.8216156240574994" xyz="-0.11865533044662924 0.03931809451895171 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 2.6082976043693034" xyz="-0.10764207904906418 0.06354669793148197 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 2.3949795846811077" xyz="-0.0917491664076544 0.08489458441797416 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 2.181661564992912" xyz="-0.07169705454388077 0.10239400553612396 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 1.968343545304716" xyz="-0.04839475147750006 0.11525167256673981 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 1.7550255256165201" xyz="-0.022898603817290808 0.1228847181028575 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 1.5417075059283243" xyz="0.0036355898428889477 0.12494711876027507 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 1.3283894862401284" xyz="0.030004973913625763 0.1213453812077025 0.01"/>
      <geometry>
        <box size="0.030000000000000013 0.027997990084075705 0.02"/>
      </geometry>
      <material name="blue"/>
    </visual>
  </link>
  <joint name="footA_free" type="floating">
    <parent link="ground"/>
    <child link="footA"/>
  </joint>
  <loop_closure name="footA_ground" pose="runtime" type="weld">
    <link1 link="footA" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="world" rpy="0 0 0" xyz="0 0 0"/>
  </loop_closure>
  <link name="footB">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.08"/>
      <mass value="2.0"/>
      <inertia ixx="0.003" ixy="0.0" ixz="0.0" iyy="0.003" iyz="0.0" izz="0.005"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="-0.04209881193059827 0.13352037310475176 0.095"/>
      <geometry>
        <cylinder length="0.19" radius="0.012"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.13668144099679067 0.03030154595133446 0.095"/>
      <geometry>
        <cylinder length="0.19" radius="0.012"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0.1366814409967907 -0.030301545951334406 0.095"/>
      <geometry>
        <cylinder length="0.19" radius="0.012"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.042098811930598216 -0.1335203731047518 0.095"/>
      <geometry>
        <cylinder length="0.19" radius="0.012"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.09458262906619241 -0.1032188271534174 0.095"/>
      <geometry>
        <cylinder length="0.19" radius="0.012"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="-0.0945826290661924 0.10321882715341743 0.095"/>
      <geometry>
        <cylinder length="0.19" radius="0.012"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin rpy="0 0 8.261225126106492" xyz="-0.02772558362274089 0.06427512748161922 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 8.028514559173916" xyz="-0.012155372436685092 0.06893654271085457 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 7.795803992241339" xyz="0.004070138023733284 0.06988157107898878 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 7.563093425308761" xyz="0.020076226289776355 0.06705926586208422 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 7.3303828583761845" xyz="0.03499999999999998 0.060621778264910726 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 7.097672291443607" xyz="0.04803691465081134 0.05091615491011343 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 6.86496172451103" xyz="0.05848414679890555 0.03846562846495644 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 6.632251157578453" xyz="0.0657784834550136 0.023941410032796828 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 6.399540590645875" xyz="0.06952668504193601 0.008126503988766132 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 6.166830023713298" xyz="0.06952668504193601 -0.008126503988766104 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 5.934119456780721" xyz="0.0657784834550136 -0.023941410032796803 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 5.701408889848143" xyz="0.05848414679890556 -0.038465628464956415 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 5.468698322915566" xyz="0.04803691465081136 -0.050916154910113406 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 5.235987755982989" xyz="0.03500000000000001 -0.060621778264910706 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 5.0032771890504115" xyz="0.020076226289776324 -0.06705926586208423 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 4.770566622117834" xyz="0.004070138023733311 -0.06988157107898878 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 4.537856055185257" xyz="-0.012155372436685125 -0.06893654271085457 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
    <visual>
      <origin rpy="0 0 4.30514548825268" xyz="-0.027725583622740982 -0.06427512748161919 0.01"/>
      <geometry>
        <box size="0.039999999999999994 0.01710422666954443 0.02"/>
      </geometry>
      <material name="yellow"/>
    </visual>
  </link>
  <joint name="footB_free" type="floating">
    <parent link="ground"/>
    <child link="footB"/>
  </joint>
  <loop_closure name="footB_ground" pose="runtime" type="weld">
    <link1 link="footB" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="world" rpy="0 0 0" xyz="0 0 0"/>
  </loop_closure>
  <link name="A1_cross"/>
  <joint name="A1_ux" type="revolute">
    <parent link="hip"/>
    <child link="A1_cross"/>
    <origin rpy="0 0 0" xyz="0.175733281281588 -0.038959130508858 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="A1_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <mass value="0.6"/>
      <inertia ixx="0.008" ixy="0.0" ixz="0.0" iyy="0.008" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.025"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="A1_uy" type="revolute">
    <parent link="A1_cross"/>
    <child link="A1_cyl"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="A1_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <mass value="0.5"/>
      <inertia ixx="0.00667" ixy="0.0" ixz="0.0" iyy="0.00667" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.015"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="A1_l" type="prismatic">
    <parent link="A1_cyl"/>
    <child link="A1_rod"/>
    <axis xyz="0 0 -1"/>
    <limit effort="1200.0" lower="0.45" upper="0.8" velocity="0.06"/>
  </joint>
  <loop_closure name="A1_S" type="spherical">
    <link1 link="A1_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="footA" rpy="0 0 0" xyz="0.094582629066192 -0.103218827153417 0.19"/>
  </loop_closure>
  <link name="A2_cross"/>
  <joint name="A2_ux" type="revolute">
    <parent link="hip"/>
    <child link="A2_cross"/>
    <origin rpy="0 0 0" xyz="0.175733281281588 0.038959130508858 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="A2_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <mass value="0.6"/>
      <inertia ixx="0.008" ixy="0.0" ixz="0.0" iyy="0.008" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.025"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="A2_uy" type="revolute">
    <parent link="A2_cross"/>
    <child link="A2_cyl"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="A2_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <mass value="0.5"/>
      <inertia ixx="0.00667" ixy="0.0" ixz="0.0" iyy="0.00667" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.015"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="A2_l" type="prismatic">
    <parent link="A2_cyl"/>
    <child link="A2_rod"/>
    <axis xyz="0 0 -1"/>
    <limit effort="1200.0" lower="0.45" upper="0.8" velocity="0.06"/>
  </joint>
  <loop_closure name="A2_S" type="spherical">
    <link1 link="A2_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="footA" rpy="0 0 0" xyz="0.094582629066192 0.103218827153417 0.19"/>
  </loop_closure>
  <link name="A3_cross"/>
  <joint name="A3_ux" type="revolute">
    <parent link="hip"/>
    <child link="A3_cross"/>
    <origin rpy="0 0 0" xyz="-0.054127043910769 0.171669051134681 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="A3_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <mass value="0.6"/>
      <inertia ixx="0.008" ixy="0.0" ixz="0.0" iyy="0.008" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.025"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="A3_uy" type="revolute">
    <parent link="A3_cross"/>
    <child link="A3_cyl"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="A3_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <mass value="0.5"/>
      <inertia ixx="0.00667" ixy="0.0" ixz="0.0" iyy="0.00667" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.015"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="A3_l" type="prismatic">
    <parent link="A3_cyl"/>
    <child link="A3_rod"/>
    <axis xyz="0 0 -1"/>
    <limit effort="1200.0" lower="0.45" upper="0.8" velocity="0.06"/>
  </joint>
  <loop_closure name="A3_S" type="spherical">
    <link1 link="A3_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="footA" rpy="0 0 0" xyz="0.042098811930598 0.133520373104752 0.19"/>
  </loop_closure>
  <link name="A4_cross"/>
  <joint name="A4_ux" type="revolute">
    <parent link="hip"/>
    <child link="A4_cross"/>
    <origin rpy="0 0 0" xyz="-0.121606237370819 0.132709920625822 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="A4_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <mass value="0.6"/>
      <inertia ixx="0.008" ixy="0.0" ixz="0.0" iyy="0.008" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.025"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="A4_uy" type="revolute">
    <parent link="A4_cross"/>
    <child link="A4_cyl"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="A4_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <mass value="0.5"/>
      <inertia ixx="0.00667" ixy="0.0" ixz="0.0" iyy="0.00667" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.015"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="A4_l" type="prismatic">
    <parent link="A4_cyl"/>
    <child link="A4_rod"/>
    <axis xyz="0 0 -1"/>
    <limit effort="1200.0" lower="0.45" upper="0.8" velocity="0.06"/>
  </joint>
  <loop_closure name="A4_S" type="spherical">
    <link1 link="A4_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="footA" rpy="0 0 0" xyz="-0.136681440996791 0.030301545951334 0.19"/>
  </loop_closure>
  <link name="A5_cross"/>
  <joint name="A5_ux" type="revolute">
    <parent link="hip"/>
    <child link="A5_cross"/>
    <origin rpy="0 0 0" xyz="-0.121606237370819 -0.132709920625822 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="A5_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <mass value="0.6"/>
      <inertia ixx="0.008" ixy="0.0" ixz="0.0" iyy="0.008" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.025"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="A5_uy" type="revolute">
    <parent link="A5_cross"/>
    <child link="A5_cyl"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="A5_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <mass value="0.5"/>
      <inertia ixx="0.00667" ixy="0.0" ixz="0.0" iyy="0.00667" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.015"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="A5_l" type="prismatic">
    <parent link="A5_cyl"/>
    <child link="A5_rod"/>
    <axis xyz="0 0 -1"/>
    <limit effort="1200.0" lower="0.45" upper="0.8" velocity="0.06"/>
  </joint>
  <loop_closure name="A5_S" type="spherical">
    <link1 link="A5_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="footA" rpy="0 0 0" xyz="-0.136681440996791 -0.030301545951334 0.19"/>
  </loop_closure>
  <link name="A6_cross"/>
  <joint name="A6_ux" type="revolute">
    <parent link="hip"/>
    <child link="A6_cross"/>
    <origin rpy="0 0 0" xyz="-0.054127043910769 -0.171669051134681 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="A6_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <mass value="0.6"/>
      <inertia ixx="0.008" ixy="0.0" ixz="0.0" iyy="0.008" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.025"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="A6_uy" type="revolute">
    <parent link="A6_cross"/>
    <child link="A6_cyl"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="A6_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <mass value="0.5"/>
      <inertia ixx="0.00667" ixy="0.0" ixz="0.0" iyy="0.00667" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.015"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="A6_l" type="prismatic">
    <parent link="A6_cyl"/>
    <child link="A6_rod"/>
    <axis xyz="0 0 -1"/>
    <limit effort="1200.0" lower="0.45" upper="0.8" velocity="0.06"/>
  </joint>
  <loop_closure name="A6_S" type="spherical">
    <link1 link="A6_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="footA" rpy="0 0 0" xyz="0.042098811930598 -0.133520373104752 0.19"/>
  </loop_closure>
  <transmission name="A1_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="A1_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="A1_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="A2_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="A2_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="A2_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="A3_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="A3_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="A3_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="A4_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="A4_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="A4_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="A5_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="A5_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="A5_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="A6_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="A6_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="A6_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="B1_cross"/>
  <joint name="B1_ux" type="revolute">
    <parent link="hip"/>
    <child link="B1_cross"/>
    <origin rpy="0 0 0" xyz="-0.175733281281588 0.038959130508858 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="B1_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <mass value="0.6"/>
      <inertia ixx="0.008" ixy="0.0" ixz="0.0" iyy="0.008" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.025"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="B1_uy" type="revolute">
    <parent link="B1_cross"/>
    <child link="B1_cyl"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="B1_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <mass value="0.5"/>
      <inertia ixx="0.00667" ixy="0.0" ixz="0.0" iyy="0.00667" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.015"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="B1_l" type="prismatic">
    <parent link="B1_cyl"/>
    <child link="B1_rod"/>
    <axis xyz="0 0 -1"/>
    <limit effort="1200.0" lower="0.45" upper="0.8" velocity="0.06"/>
  </joint>
  <loop_closure name="B1_S" type="spherical">
    <link1 link="B1_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="footB" rpy="0 0 0" xyz="-0.094582629066192 0.103218827153417 0.19"/>
  </loop_closure>
  <link name="B2_cross"/>
  <joint name="B2_ux" type="revolute">
    <parent link="hip"/>
    <child link="B2_cross"/>
    <origin rpy="0 0 0" xyz="-0.175733281281588 -0.038959130508858 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="B2_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <mass value="0.6"/>
      <inertia ixx="0.008" ixy="0.0" ixz="0.0" iyy="0.008" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.025"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="B2_uy" type="revolute">
    <parent link="B2_cross"/>
    <child link="B2_cyl"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="B2_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <mass value="0.5"/>
      <inertia ixx="0.00667" ixy="0.0" ixz="0.0" iyy="0.00667" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.015"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="B2_l" type="prismatic">
    <parent link="B2_cyl"/>
    <child link="B2_rod"/>
    <axis xyz="0 0 -1"/>
    <limit effort="1200.0" lower="0.45" upper="0.8" velocity="0.06"/>
  </joint>
  <loop_closure name="B2_S" type="spherical">
    <link1 link="B2_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="footB" rpy="0 0 0" xyz="-0.094582629066192 -0.103218827153417 0.19"/>
  </loop_closure>
  <link name="B3_cross"/>
  <joint name="B3_ux" type="revolute">
    <parent link="hip"/>
    <child link="B3_cross"/>
    <origin rpy="0 0 0" xyz="0.054127043910769 -0.171669051134681 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="B3_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <mass value="0.6"/>
      <inertia ixx="0.008" ixy="0.0" ixz="0.0" iyy="0.008" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.025"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="B3_uy" type="revolute">
    <parent link="B3_cross"/>
    <child link="B3_cyl"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="B3_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <mass value="0.5"/>
      <inertia ixx="0.00667" ixy="0.0" ixz="0.0" iyy="0.00667" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.015"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="B3_l" type="prismatic">
    <parent link="B3_cyl"/>
    <child link="B3_rod"/>
    <axis xyz="0 0 -1"/>
    <limit effort="1200.0" lower="0.45" upper="0.8" velocity="0.06"/>
  </joint>
  <loop_closure name="B3_S" type="spherical">
    <link1 link="B3_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="footB" rpy="0 0 0" xyz="-0.042098811930598 -0.133520373104752 0.19"/>
  </loop_closure>
  <link name="B4_cross"/>
  <joint name="B4_ux" type="revolute">
    <parent link="hip"/>
    <child link="B4_cross"/>
    <origin rpy="0 0 0" xyz="0.121606237370819 -0.132709920625822 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="B4_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <mass value="0.6"/>
      <inertia ixx="0.008" ixy="0.0" ixz="0.0" iyy="0.008" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.025"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="B4_uy" type="revolute">
    <parent link="B4_cross"/>
    <child link="B4_cyl"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="B4_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <mass value="0.5"/>
      <inertia ixx="0.00667" ixy="0.0" ixz="0.0" iyy="0.00667" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.015"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="B4_l" type="prismatic">
    <parent link="B4_cyl"/>
    <child link="B4_rod"/>
    <axis xyz="0 0 -1"/>
    <limit effort="1200.0" lower="0.45" upper="0.8" velocity="0.06"/>
  </joint>
  <loop_closure name="B4_S" type="spherical">
    <link1 link="B4_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="footB" rpy="0 0 0" xyz="0.136681440996791 -0.030301545951334 0.19"/>
  </loop_closure>
  <link name="B5_cross"/>
  <joint name="B5_ux" type="revolute">
    <parent link="hip"/>
    <child link="B5_cross"/>
    <origin rpy="0 0 0" xyz="0.121606237370819 0.132709920625822 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="B5_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <mass value="0.6"/>
      <inertia ixx="0.008" ixy="0.0" ixz="0.0" iyy="0.008" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.025"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="B5_uy" type="revolute">
    <parent link="B5_cross"/>
    <child link="B5_cyl"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="B5_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <mass value="0.5"/>
      <inertia ixx="0.00667" ixy="0.0" ixz="0.0" iyy="0.00667" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.015"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="B5_l" type="prismatic">
    <parent link="B5_cyl"/>
    <child link="B5_rod"/>
    <axis xyz="0 0 -1"/>
    <limit effort="1200.0" lower="0.45" upper="0.8" velocity="0.06"/>
  </joint>
  <loop_closure name="B5_S" type="spherical">
    <link1 link="B5_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="footB" rpy="0 0 0" xyz="0.136681440996791 0.030301545951334 0.19"/>
  </loop_closure>
  <link name="B6_cross"/>
  <joint name="B6_ux" type="revolute">
    <parent link="hip"/>
    <child link="B6_cross"/>
    <origin rpy="0 0 0" xyz="0.054127043910769 0.171669051134681 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="B6_cyl">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <mass value="0.6"/>
      <inertia ixx="0.008" ixy="0.0" ixz="0.0" iyy="0.008" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 -0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.025"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="B6_uy" type="revolute">
    <parent link="B6_cross"/>
    <child link="B6_cyl"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.0" lower="-1.2" upper="1.2" velocity="10.0"/>
  </joint>
  <link name="B6_rod">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <mass value="0.5"/>
      <inertia ixx="0.00667" ixy="0.0" ixz="0.0" iyy="0.00667" iyz="0.0" izz="0.0001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.2"/>
      <geometry>
        <cylinder length="0.4" radius="0.015"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="B6_l" type="prismatic">
    <parent link="B6_cyl"/>
    <child link="B6_rod"/>
    <axis xyz="0 0 -1"/>
    <limit effort="1200.0" lower="0.45" upper="0.8" velocity="0.06"/>
  </joint>
  <loop_closure name="B6_S" type="spherical">
    <link1 link="B6_rod" rpy="0 0 0" xyz="0 0 0"/>
    <link2 link="footB" rpy="0 0 0" xyz="-0.042098811930598 0.133520373104752 0.19"/>
  </loop_closure>
  <transmission name="B1_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="B1_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="B1_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="B2_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="B2_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="B2_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="B3_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="B3_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="B3_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="B4_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="B4_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="B4_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="B5_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="B5_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="B5_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="B6_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="B6_l">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="B6_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <task coordinates="x y z roll pitch yaw" link="hip"/>
  <phase closures="A1_S A2_S A3_S A4_S A5_S A6_S B1_S B2_S B3_S B4_S B5_S B6_S footA_ground footB_ground" name="double"/>
  <phase closures="A1_S A2_S A3_S A4_S A5_S A6_S B1_S B2_S B3_S B4_S B5_S B6_S footA_ground" default="true" name="stance_A"/>
  <phase closures="A1_S A2_S A3_S A4_S A5_S A6_S B1_S B2_S B3_S B4_S B5_S B6_S footB_ground" name="stance_B"/>
  <home>
    <joint name="hip_free" value="0 0 0.62 0 0 0 1"/>
    <joint name="footA_free" value="0 0 0 0 0 0 1"/>
    <joint name="footB_free" value="0 0 0 0 0 0 1"/>
    <joint name="A1_ux" value="-0.14834335516346414"/>
    <joint name="A1_uy" value="0.18452646217946764"/>
    <joint name="A1_l" value="0.4422835481541619"/>
    <joint name="A2_ux" value="0.14834335516346414"/>
    <joint name="A2_uy" value="0.18452646217946764"/>
    <joint name="A2_l" value="0.4422835481541619"/>
    <joint name="A3_ux" value="-0.08848618708219082"/>
    <joint name="A3_uy" value="-0.21932002323040956"/>
    <joint name="A3_l" value="0.4422835481541618"/>
    <joint name="A4_ux" value="-0.2338035314910417"/>
    <joint name="A4_uy" value="0.03409153298558442"/>
    <joint name="A4_l" value="0.4422835481541618"/>
    <joint name="A5_ux" value="0.2338035314910417"/>
    <joint name="A5_uy" value="0.03409153298558458"/>
    <joint name="A5_l" value="0.4422835481541618"/>
    <joint name="A6_ux" value="0.08848618708219087"/>
    <joint name="A6_uy" value="-0.21932002323040967"/>
    <joint name="A6_l" value="0.4422835481541618"/>
    <joint name="B1_ux" value="0.14834335516346414"/>
    <joint name="B1_uy" value="-0.18452646217946764"/>
    <joint name="B1_l" value="0.4422835481541619"/>
    <joint name="B2_ux" value="-0.14834335516346417"/>
    <joint name="B2_uy" value="-0.18452646217946767"/>
    <joint name="B2_l" value="0.4422835481541619"/>
    <joint name="B3_ux" value="0.08848618708219087"/>
    <joint name="B3_uy" value="0.21932002323040936"/>
    <joint name="B3_l" value="0.4422835481541618"/>
    <joint name="B4_ux" value="0.2338035314910418"/>
    <joint name="B4_uy" value="-0.03409153298558458"/>
    <joint name="B4_l" value="0.4422835481541618"/>
    <joint name="B5_ux" value="-0.23380353149104158"/>
    <joint name="B5_uy" value="-0.03409153298558439"/>
    <joint name="B5_l" value="0.4422835481541618"/>
    <joint name="B6_ux" value="-0.08848618708219087"/>
    <joint name="B6_uy" value="0.21932002323040967"/>
    <joint name="B6_l" value="0.4422835481541618"/>
  </home>
</robot>
