<?xml version="1.0"?>
<object>
  <target>
    <distance>far</distance>
    <heading>0</heading>
    <radius>5</radius>
  </target>
</object>
