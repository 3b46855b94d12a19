<?xml version="1.0"?>
<object>
  <target>
    <name>T1</name>
    <distance>350.5</distance>
    <heading>0</heading>
    <radius>5</radius>
  </target>
