#pragma once
// Small synthetic URDFs for the sim tests.

#include <string>

namespace easel::sim::test {

/// base -(revolute z)-> upper -(continuous y)-> fore -(prismatic x)-> slider -(fixed)-> tip. Every
/// moving link has mass; `mesh_uri` is the visual of `upper` (a file the test writes, or a missing
/// one).
inline std::string three_joint_urdf(const std::string& mesh_uri = "meshes/part.obj",
                                    const std::string& second_type = "continuous",
                                    const std::string& fore_mass = "1.0") {
  return R"(<?xml version="1.0"?>
<robot name="tri">
  <gazebo><plugin name="ignored" filename="none.so"/></gazebo>
  <material name="red"><color rgba="1 0 0 1"/></material>
  <link name="base">
    <collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
    <inertial><mass value="5"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <link name="upper">
    <visual><origin xyz="0 0 0.2"/><geometry><mesh filename=")" +
         mesh_uri + R"(" scale="0.5 0.5 0.5"/></geometry><material name="red"/></visual>
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.05" length="0.4"/></geometry></collision>
    <inertial><origin xyz="0 0 0.2"/><mass value="2"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.002"/></inertial>
  </link>
  <link name="fore">
    <collision><geometry><sphere radius="0.04"/></geometry></collision>
    <inertial><mass value=")" +
         fore_mass +
         R"("/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="slider">
    <inertial><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="2"/><dynamics damping="0.5" friction="0.1"/>
  </joint>
  <joint name="j2" type=")" +
         second_type + R"(">
    <parent link="upper"/><child link="fore"/><origin xyz="0 0 0.4" rpy="0 0.3 0"/><axis xyz="0 2 0"/>
    <limit lower="-1" upper="1" effort="30" velocity="3"/>
  </joint>
  <joint name="j3" type="prismatic">
    <parent link="fore"/><child link="slider"/><origin xyz="0.3 0 0" rpy="0.1 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.1" effort="20" velocity="0.5"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="slider"/><child link="tip"/><origin xyz="0.05 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <transmission name="t1"><type>transmission_interface/SimpleTransmission</type></transmission>
</robot>
)";
}

}  // namespace easel::sim::test
