<?xml version="1.0"?>
<!-- Test fixture: minimal Viper-class arm with primitive shapes (loads). -->
<robot name="fixture">
  <link name="world"/>
  <link name="base_link"><collision><geometry><cylinder radius="0.1" length="0.2"/></geometry></collision></link>
  <joint name="world_base" type="fixed"><parent link="world"/><child link="base_link"/></joint>
  <link name="link1"><collision><geometry><cylinder radius="0.09" length="0.3"/></geometry></collision></link>
  <joint name="joint1" type="revolute"><parent link="base_link"/><child link="link1"/>
    <origin xyz="1e37 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" velocity="5" effort="0"/></joint>
  <link name="link2"><collision><geometry><box size="0.3 0.1 0.1"/></geometry></collision></link>
  <joint name="joint2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="0.075 0 0.335" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-3.3" upper="0.78" velocity="5" effort="0"/></joint>
  <link name="link3"/>
  <joint name="joint3" type="revolute"><parent link="link2"/><child link="link3"/>
    <origin xyz="0.270 0 0" rpy="0 0 3.141592653589793"/><axis xyz="0 0 1"/><limit lower="-0.5" upper="4.4" velocity="6" effort="0"/></joint>
  <link name="link4"><collision><geometry><cylinder radius="0.04" length="0.2"/></geometry></collision></link>
  <joint name="joint4" type="revolute"><parent link="link3"/><child link="link4"/>
    <origin xyz="0.090 0 0" rpy="1.5707963267948966 0 3.141592653589793"/><axis xyz="0 0 1"/><limit lower="-3.3" upper="3.3" velocity="6" effort="0"/></joint>
  <link name="link5"/>
  <joint name="joint5" type="revolute"><parent link="link4"/><child link="link5"/>
    <origin xyz="0 0 0.295" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-2.09" upper="2.09" velocity="6" effort="0"/></joint>
  <link name="link6"/>
  <joint name="joint6" type="revolute"><parent link="link5"/><child link="link6"/>
    <origin xyz="0 -0.080 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-6.28" upper="6.28" velocity="10" effort="0"/></joint>
  <link name="probe"><collision><geometry><box size="0.05 0.05 0.08"/></geometry></collision></link>
  <joint name="flange_probe" type="fixed"><parent link="link6"/><child link="probe"/></joint>
  <link name="tcp"/>
  <joint name="probe_tcp" type="fixed"><parent link="probe"/><child link="tcp"/><origin xyz="0 0 0.14" rpy="0 0 0"/></joint>
  <link name="slider"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="slide" type="prismatic"><parent link="world"/><child link="slider"/>
    <origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.5" upper="0.5" velocity="0.2" effort="0"/></joint>
</robot>
