<?xml version="1.0"?>
<object>
  <target><distance>&#49;0</distance><heading>0</heading></target>
</object>
