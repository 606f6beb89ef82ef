<?xml version="1.0"?>
<!--
  A planar arm for the XZ plane (x forward, z up): a base, an upper arm (a box), a forearm (a
  cylinder laid along x) and a gripper (a sphere) fixed to the forearm. The two revolute joints
  turn about y, the plane normal. Their axes are written as "0 -1 0": in the XZ plane the
  positive planar angle turns x towards z, which is a rotation about -y. With "0 1 0" the import
  would still work, but the dof would count the angle about -y, that is minus the URDF angle.
  Used by planar-arm.toml; every value below is in SI units (m, kg, kg m^2, rad).
-->
<robot name="planar_arm">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.1"/></geometry>
    </collision>
  </link>

  <!-- a 0.5 m x 0.04 m x 0.08 m box of 2 kg, rolled by 0.3 rad about its long axis (x): the
       roll mixes iyy and izz in the inertia about the plane normal and widens its shadow -->
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0.3 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00133333" ixy="0" ixz="0" iyy="0.04273333" iyz="0" izz="0.04193333"/>
    </inertial>
    <visual>
      <origin xyz="0.25 0 0" rpy="0.3 0 0"/>
      <geometry><box size="0.5 0.04 0.08"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.25 0 0" rpy="0.3 0 0"/>
      <geometry><box size="0.5 0.04 0.08"/></geometry>
    </collision>
  </link>

  <!-- a cylinder of radius 0.03 m and length 0.4 m, turned to lie along x -->
  <link name="forearm">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00054" ixy="0" ixz="0" iyy="0.01627" iyz="0" izz="0.01627"/>
    </inertial>
    <collision>
      <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.4"/></geometry>
    </collision>
  </link>

  <link name="gripper">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000192" ixy="0" ixz="0" iyy="0.000192" iyz="0" izz="0.000192"/>
    </inertial>
    <collision>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>

  <joint name="shoulder" type="revolute">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="upper_arm"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1" upper="3.1" effort="100" velocity="5"/>
    <dynamics damping="0.1"/>
  </joint>

  <!-- the elbow's frame starts bent up by 0.5 rad (a rotation of -0.5 rad about y) -->
  <joint name="elbow" type="continuous">
    <origin xyz="0.5 0 0" rpy="0 -0.5 0"/>
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <axis xyz="0 -1 0"/>
  </joint>

  <joint name="wrist" type="fixed">
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <parent link="forearm"/>
    <child link="gripper"/>
  </joint>
</robot>
