<?xml version="1.0"?>
<robot name="bad_xml">
  <link name="base">
  <joint name="j1" type="revolute">
</robot>
