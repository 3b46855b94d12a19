<?xml version="1.0"?>
<object>
  <target>
    <distance>350</distance>
    <heading>NaN</heading>
    <radius>5</radius>
  </target>
</object>
