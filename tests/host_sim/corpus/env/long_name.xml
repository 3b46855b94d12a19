<?xml version="1.0"?>
<object>
  <target>
    <name>ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefg</name>
    <distance>100</distance><heading>0</heading><radius>5</radius>
  </target>
</object>
