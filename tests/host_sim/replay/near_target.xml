<?xml version="1.0"?>
<object>
  <target><name>T1</name><distance>40</distance><heading>10</heading><radius>5</radius></target>
</object>
