<?xml version="1.0"?>
<!-- a one-link arm whose collision is a mesh given by package://, for the package_paths test -->
<robot name="mesh_arm">
  <link name="root"/>
  <link name="paddle">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.003"/>
    </inertial>
    <collision>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://arm_pkg/meshes/paddle.stl" scale="2 1 1"/></geometry>
    </collision>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="root"/>
    <child link="paddle"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
