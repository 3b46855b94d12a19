<?xml version="1.0"?>
<scenario name="x">
  <robot x="0" y="0" radius="250"/>
  <target name="T1" x="0" y="999" radius="5"/>
  <goal object="two words" task="reach"/>
</scenario>
