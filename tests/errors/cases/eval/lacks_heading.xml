<?xml version="1.0"?>
<object>
  <target><distance>100</distance></target>
</object>
