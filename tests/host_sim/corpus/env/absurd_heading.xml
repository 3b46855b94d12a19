<?xml version="1.0"?>
<object>
  <target>
    <distance>100</distance>
    <heading>721</heading>
    <radius>5</radius>
  </target>
</object>
