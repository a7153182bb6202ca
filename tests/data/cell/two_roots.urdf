<?xml version="1.0"?>
<robot name="two_roots">
  <link name="base_link"/>
  <link name="child"/>
  <joint name="j" type="fixed"><parent link="base_link"/><child link="child"/></joint>
  <link name="stray"/>
</robot>
