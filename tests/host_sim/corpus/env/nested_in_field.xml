<?xml version="1.0"?>
<object>
  <target>
    <distance><value>100</value></distance>
    <heading>0</heading>
    <radius>5</radius>
  </target>
</object>
