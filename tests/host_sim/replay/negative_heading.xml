<?xml version="1.0"?>
<object>
  <target><name>T1</name><distance>800</distance><heading>-45</heading><radius>5</radius></target>
  <obstacle><name>O1</name><distance>700</distance><heading>-10</heading><radius>50</radius></obstacle>
</object>
