<?xml version="1.0"?>
<!--
  A small revolute-revolute-prismatic arm written the way robot descriptions usually are: xacro
  macros and arguments, meshes by package:// path (never opened by arm_suite), and no
  acceleration or jerk limits (those come from config/joint_limits/rrp_arm.yaml or the defaults).
  Arguments: prefix (link/joint name prefix), upper_length (m), tool_length (m).
  Example: arm_bringup, robot config/robots/rrp_arm.urdf.xacro, -p xacro_arguments:="tool_length:=0.2".
-->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="rrp_arm">
  <xacro:arg name="prefix" default=""/>
  <xacro:arg name="upper_length" default="0.4"/>
  <xacro:arg name="tool_length" default="0.1"/>
  <xacro:property name="p" value="$(arg prefix)"/>

  <!-- A link with a solid-cylinder inertia (m (3 r^2 + h^2) / 12 across, m r^2 / 2 along z). -->
  <xacro:macro name="cylinder_link" params="name mass radius length">
    <link name="${name}">
      <visual>
        <geometry><mesh filename="package://rrp_arm_description/meshes/${name}.dae"/></geometry>
      </visual>
      <collision>
        <geometry><cylinder radius="${radius}" length="${length}"/></geometry>
      </collision>
      <inertial>
        <origin xyz="0 0 ${length / 2}" rpy="0 0 0"/>
        <mass value="${mass}"/>
        <inertia ixx="${mass * (3 * radius**2 + length**2) / 12}" ixy="0" ixz="0"
                 iyy="${mass * (3 * radius**2 + length**2) / 12}" iyz="0"
                 izz="${mass * radius**2 / 2}"/>
      </inertial>
    </link>
  </xacro:macro>

  <link name="${p}base_link"/>
  <xacro:cylinder_link name="${p}column" mass="4.0" radius="0.06" length="0.3"/>
  <xacro:cylinder_link name="${p}upper_arm" mass="2.5" radius="0.04" length="$(arg upper_length)"/>
  <xacro:cylinder_link name="${p}slider" mass="0.8" radius="0.02" length="0.25"/>
  <link name="${p}tool0"/>

  <joint name="${p}joint_1" type="revolute">
    <parent link="${p}base_link"/>
    <child link="${p}column"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="2.0" effort="80.0"/>
  </joint>
  <joint name="${p}joint_2" type="revolute">
    <parent link="${p}column"/>
    <child link="${p}upper_arm"/>
    <origin xyz="0 0 0.3" rpy="${pi / 2} 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.9" upper="1.9" velocity="2.0" effort="50.0"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <joint name="${p}joint_3" type="prismatic">
    <parent link="${p}upper_arm"/>
    <child link="${p}slider"/>
    <origin xyz="0 0 $(arg upper_length)" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.2" velocity="0.5" effort="100.0"/>
  </joint>
  <joint name="${p}tool_joint" type="fixed">
    <parent link="${p}slider"/>
    <child link="${p}tool0"/>
    <origin xyz="0 0 ${0.25 + $(arg tool_length)}" rpy="0 ${pi / 2} 0"/>
  </joint>
</robot>
