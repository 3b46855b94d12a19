<?xml version="1.0"?>
<object>
  <target><distance>100</distance><heading>0</heading><speed>3</speed></target>
</object>
