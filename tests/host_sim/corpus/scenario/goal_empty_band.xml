<?xml version="1.0"?>
<scenario name="x">
  <robot x="0" y="0" radius="250"/>
  <target name="T1" x="0" y="999" radius="5" vx="0" vy="100"/>
  <goal object="T1" task="follow" min="1200" max="900"/>
</scenario>
