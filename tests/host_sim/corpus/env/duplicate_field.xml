<?xml version="1.0"?>
<object>
  <target>
    <distance>100</distance>
    <distance>200</distance>
    <heading>0</heading>
    <radius>5</radius>
  </target>
</object>
