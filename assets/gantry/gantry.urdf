<?xml version="1.0"?>
<!-- A 3-axis Cartesian gantry (a GRBL plotter's kinematics) for the simulated studio: written by
     hand, primitives only. base_link is the machine's zero (GRBL's default: homed to the
     switches at X, Y and Z maximum), so the machine works in negative space, like
     assets/grbl/plotter-studio.json: X in [-600, 0] mm, Y in [-450, 0] mm, Z in [-80, 0] mm.
     The bridge runs along Y on two rails, the carriage along X on the bridge, the Z slide carries
     the brush (the scene's tool, mounted pointing down); head_z's frame is the brush tip, so the
     joint positions are the machine position (MPos) in metres. -->
<robot name="easel_gantry">
  <material name="aluminium"><color rgba="0.72 0.74 0.77 1"/></material>
  <material name="graphite"><color rgba="0.2 0.2 0.22 1"/></material>
  <material name="orange"><color rgba="0.9 0.45 0.12 1"/></material>
  <link name="base_link">
    <!-- the two Y rails on the bed, outside the X travel -->
    <visual><origin xyz="0.06 -0.225 -0.065"/><geometry><box size="0.03 0.53 0.02"/></geometry>
      <material name="aluminium"/></visual>
    <visual><origin xyz="-0.66 -0.225 -0.065"/><geometry><box size="0.03 0.53 0.02"/></geometry>
      <material name="aluminium"/></visual>
    <inertial><origin xyz="-0.3 -0.225 -0.065"/><mass value="6"/>
      <inertia ixx="0.15" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.35"/></inertial>
  </link>
  <link name="bridge">
    <visual><origin xyz="0.06 0 0.0725"/><geometry><box size="0.03 0.04 0.255"/></geometry>
      <material name="graphite"/></visual>
    <visual><origin xyz="-0.66 0 0.0725"/><geometry><box size="0.03 0.04 0.255"/></geometry>
      <material name="graphite"/></visual>
    <visual><origin xyz="-0.3 0 0.215"/><geometry><box size="0.75 0.04 0.03"/></geometry>
      <material name="aluminium"/></visual>
    <inertial><origin xyz="-0.3 0 0.17"/><mass value="3"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.15" iyz="0" izz="0.15"/></inertial>
  </link>
  <link name="carriage">
    <visual><origin xyz="0 -0.03 0.2"/><geometry><box size="0.07 0.02 0.08"/></geometry>
      <material name="orange"/></visual>
    <inertial><origin xyz="0 -0.03 0.2"/><mass value="0.8"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0007" iyz="0" izz="0.0004"/></inertial>
  </link>
  <link name="z_slide">
    <!-- the brush holder beside the brush (the brush itself is the scene's tool) -->
    <visual><origin xyz="0 -0.015 0.165"/><geometry><box size="0.03 0.01 0.1"/></geometry>
      <material name="graphite"/></visual>
    <inertial><origin xyz="0 -0.015 0.165"/><mass value="0.3"/>
      <inertia ixx="0.00025" ixy="0" ixz="0" iyy="0.00027" iyz="0" izz="0.00003"/></inertial>
  </link>
  <joint name="gantry_y" type="prismatic">
    <parent link="base_link"/><child link="bridge"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.45" upper="0" effort="400" velocity="0.15"/><dynamics damping="0" friction="0"/>
  </joint>
  <joint name="carriage_x" type="prismatic">
    <parent link="bridge"/><child link="carriage"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0" effort="200" velocity="0.15"/><dynamics damping="0" friction="0"/>
  </joint>
  <joint name="head_z" type="prismatic">
    <parent link="carriage"/><child link="z_slide"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.08" upper="0" effort="100" velocity="0.15"/><dynamics damping="0" friction="0"/>
  </joint>
</robot>
