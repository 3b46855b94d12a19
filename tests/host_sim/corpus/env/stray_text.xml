<?xml version="1.0"?>
<object>
  hello
  <target><distance>100</distance><heading>0</heading><radius>5</radius></target>
</object>
