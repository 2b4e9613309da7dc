<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 14 R820 with a Robotiq-style 3-finger gripper, for TMA-rs.

  Written from the arm's public kinematics (not from KUKA meshes):
    base to A2 0.36 m (0.1575 + 0.2025), A2 to A4 0.42 m (0.2045 + 0.2155),
    A4 to A6 0.40 m (0.1845 + 0.2155), A6 to flange 0.126 m (0.081 + 0.045).
  Joint frames follow the widely used drake / iiwa_description convention: every
  joint turns about the z axis of its child link frame, link frame k sits at the
  origin of joint k. At zero angles the arm stands straight up.

  Limits: position +-170, +-120, +-170, +-120, +-170, +-120, +-175 deg;
  velocity 85, 85, 100, 75, 130, 135, 135 deg/s (KUKA data sheet);
  effort 320, 320, 176, 176, 110, 40, 40 N m (KUKA data sheet).
  Acceleration (URDF 1.2 attribute, rad/s^2): KUKA publishes none. These are a
  project choice, 8, 8, 10, 10, 15, 15, 20: every joint reaches its top speed in
  about 0.2 s, in line with the accelerations used by public iiwa planners.

  Collision geometry: one capsule per link (plus the gripper's palm and three
  fingers), radii at or above the real housings (0.15-0.16 m across at A1-A4,
  0.14 m at A5-A6, 0.12 m at the flange), segments covering the link from joint
  to joint. Capsules are URDF <capsule> elements: `length` is the cylinder part
  along the capsule's own z axis, centred on <origin>.

  Gripper (3-finger, drawn open): palm capsule 0.15 m across, its segment from
  0.035 to 0.075 m past the flange, so its rounded end stops at 0.15 m, 1 cm
  above the top of a 6 cm piece grasped at its centre (the TCP; the earlier
  segment to 0.095 m reached 1 cm into that piece, and in MuJoCo the palm
  pressed released pieces until they crept off their slots); finger A at +x,
  fingers B and C at -x, +-0.035 m in y, each 0.08 m long ending 0.208 m past
  the flange (tips included).
  Tool centre point (link `tcp`): 0.19 m past the flange on the flange axis,
  between the fingertips. TCP x axis points at finger A.

  Inertials are approximate (total arm mass 30 kg, gripper 2.3 kg): enough for a
  stable simulation, not for identification.
-->
<robot name="iiwa14" version="1.2">
  <link name="link0">
    <inertial>
      <origin xyz="-0.02 0 0.07" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03"/>
    </inertial>
    <collision name="link0_capsule">
      <origin xyz="-0.03 0 0.08" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.11" length="0.06"/></geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="link0"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="320" velocity="1.4835298641951802" acceleration="8"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 -0.03 0.12" rpy="0 0 0"/>
      <mass value="5.76"/>
      <inertia ixx="0.033" ixy="0" ixz="0" iyy="0.0333" iyz="0" izz="0.0123"/>
    </inertial>
    <collision name="link1_capsule">
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><capsule radius="0.08" length="0.2"/></geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.2025" rpy="1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="320" velocity="1.4835298641951802" acceleration="8"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.0003 0.059 0.042" rpy="0 0 0"/>
      <mass value="6.35"/>
      <inertia ixx="0.0305" ixy="0" ixz="0" iyy="0.0304" iyz="0" izz="0.011"/>
    </inertial>
    <collision name="link2_capsule">
      <origin xyz="0 0.1 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><capsule radius="0.08" length="0.2"/></geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0.2045 0" rpy="1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.7453292519943295" acceleration="10"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0.03 0.13" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.025" ixy="0" ixz="0" iyy="0.0238" iyz="0" izz="0.0076"/>
    </inertial>
    <collision name="link3_capsule">
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><capsule radius="0.075" length="0.18"/></geometry>
    </collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176" velocity="1.3089969389957472" acceleration="10"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0.067 0.034" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.017" ixy="0" ixz="0" iyy="0.0164" iyz="0" izz="0.006"/>
    </inertial>
    <collision name="link4_capsule">
      <origin xyz="0 0.09 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><capsule radius="0.075" length="0.18"/></geometry>
    </collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0.1845 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="110" velocity="2.2689280275926285" acceleration="15"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0.0001 0.021 0.076" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.0087" iyz="0" izz="0.00449"/>
    </inertial>
    <collision name="link5_capsule">
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><capsule radius="0.07" length="0.16"/></geometry>
    </collision>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="40" velocity="2.356194490192345" acceleration="15"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0.0006 0.0004" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.0049" ixy="0" ixz="0" iyy="0.0047" iyz="0" izz="0.0036"/>
    </inertial>
    <collision name="link6_capsule">
      <origin xyz="0 0.02 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><capsule radius="0.07" length="0.06"/></geometry>
    </collision>
  </link>
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0.081 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" effort="40" velocity="2.356194490192345" acceleration="20"/>
  </joint>
  <link name="link7">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <collision name="link7_capsule">
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><capsule radius="0.06" length="0.045"/></geometry>
    </collision>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="link7"/>
    <child link="palm"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
  <link name="palm">
    <inertial>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <mass value="1.9"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.005"/>
    </inertial>
    <collision name="palm_capsule">
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <geometry><capsule radius="0.075" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="finger_a_joint" type="prismatic">
    <parent link="palm"/>
    <child link="finger_a"/>
    <origin xyz="0.05 0 0.11" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.03" effort="60" velocity="0.1"/>
  </joint>
  <link name="finger_a">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="0.13"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.00002"/>
    </inertial>
    <collision name="finger_a_capsule">
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><capsule radius="0.018" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="finger_b_joint" type="prismatic">
    <parent link="palm"/>
    <child link="finger_b"/>
    <origin xyz="-0.05 0.035 0.11" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.03" effort="60" velocity="0.1"/>
  </joint>
  <link name="finger_b">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="0.13"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.00002"/>
    </inertial>
    <collision name="finger_b_capsule">
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><capsule radius="0.018" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="finger_c_joint" type="prismatic">
    <parent link="palm"/>
    <child link="finger_c"/>
    <origin xyz="-0.05 -0.035 0.11" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.03" effort="60" velocity="0.1"/>
  </joint>
  <link name="finger_c">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="0.13"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.00002"/>
    </inertial>
    <collision name="finger_c_capsule">
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><capsule radius="0.018" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="tcp_joint" type="fixed">
    <parent link="palm"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/>
  </joint>
  <link name="tcp"/>
</robot>
