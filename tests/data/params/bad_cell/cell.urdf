<?xml version="1.0"?>
<robot name="broken">
  <link name="world">
  <joint name="j" type="revolute">
</robot>
