<?xml version="1.0"?>
<scenario name="x">
  <robot x="0" y="0" radius="250"/>
  <target name="A" x="0" y="999" radius="5"/>
  <obstacle name="A" x="900" y="500" radius="5"/>
</scenario>
