<?xml version="1.0"?>
<!-- ABB IRB 140 (and 140T: same geometry). Joint origins, axes and limits from the manufacturer's
     kinematic data; collision cylinders and spheres are a conservative envelope of the arm, used as
     capsules for self-detection and for clamping the danger field near the links. SI units (m, rad, rad/s). -->
<robot name="abb_irb140">
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.052" rpy="0 0 0"/>
      <geometry><cylinder radius="0.16" length="0.104"/></geometry>
    </collision>
  </link>
  <link name="link_1">
    <collision>
      <origin xyz="0.02 0 0.12" rpy="0 0 0"/>
      <geometry><cylinder radius="0.12" length="0.24"/></geometry>
    </collision>
  </link>
  <link name="link_2">
    <collision>
      <origin xyz="0 0 0.18" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.36"/></geometry>
    </collision>
  </link>
  <link name="link_3">
    <collision>
      <origin xyz="0.03 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.08" length="0.26"/></geometry>
    </collision>
  </link>
  <link name="link_4">
    <collision>
      <origin xyz="-0.11 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.055" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="link_5">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>
  <link name="link_6">
    <collision>
      <origin xyz="-0.01 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.02"/></geometry>
    </collision>
  </link>
  <link name="tool0"/>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.104" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="3.490658503988659" effort="0"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.07 0 0.248" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.9198621771937625" velocity="3.490658503988659" effort="0"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.36" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-4.014257279586958" upper="0.8726646259971648" velocity="4.537856055185257" effort="0"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.38 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.490658503988659" upper="3.490658503988659" velocity="6.283185307179586" effort="0"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.007128639793479" upper="2.007128639793479" velocity="6.283185307179586" effort="0"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.065 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-6.981317007977318" upper="6.981317007977318" velocity="7.853981633974483" effort="0"/>
  </joint>
  <joint name="joint_6-tool0" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>
