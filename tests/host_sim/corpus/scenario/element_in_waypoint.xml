<?xml version="1.0"?>
<scenario name="x">
  <robot x="0" y="0" radius="250"/>
  <target name="T1" x="0" y="999" radius="5"/>
  <obstacle name="O1" x="900" y="900" radius="20">
    <waypoint t="1" x="0" y="900"><speed>3</speed></waypoint>
  </obstacle>
</scenario>
