<?xml version="1.0"?>
<object>
  <target><name> </name><distance>100</distance><heading>0</heading></target>
</object>
