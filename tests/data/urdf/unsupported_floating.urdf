<?xml version="1.0"?>
<robot name="floating">
  <link name="world"/>
  <link name="body"/>
  <joint name="free" type="floating">
    <parent link="world"/><child link="body"/>
  </joint>
</robot>
