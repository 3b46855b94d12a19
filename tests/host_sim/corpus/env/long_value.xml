<?xml version="1.0"?>
<object>
  <target>
    <distance>100.00000000000000000000000000000000000000000000000000000000000000000001</distance>
    <heading>0</heading><radius>5</radius>
  </target>
</object>
