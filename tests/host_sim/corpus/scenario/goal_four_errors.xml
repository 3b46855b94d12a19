<?xml version="1.0"?>
<scenario name="x">
  <robot x="0" y="0" radius="250"/>
  <obstacle name="O1" x="0" y="999" radius="5"/>
  <goal object="O9" task="follow" min="-3" max="900" settle="x"/>
  <reach_distance>50</reach_distance>
</scenario>
