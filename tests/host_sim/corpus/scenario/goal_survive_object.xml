<?xml version="1.0"?>
<scenario name="x">
  <robot x="0" y="0" radius="250"/>
  <obstacle name="O1" x="0" y="999" radius="5"/>
  <goal object="O1" task="survive"/>
</scenario>
