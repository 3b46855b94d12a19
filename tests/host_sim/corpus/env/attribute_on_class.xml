<?xml version="1.0"?>
<object>
  <target id="3"><distance>100</distance><heading>0</heading><radius>5</radius></target>
</object>
