<?xml version="1.0"?>
<robot name="no_arm">
  <link name="world"/>
  <link name="box"><collision><geometry><box size="1 1 1"/></geometry></collision></link>
  <joint name="j" type="fixed"><parent link="world"/><child link="box"/></joint>
</robot>
