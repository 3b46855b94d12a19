<?xml version="1.0"?>
<recording>
  <object t="0.00"><target><name>T1</name><distance>999</distance><heading>0</heading><radius>5</radius></target></object>
  <object t="0.01"><target><name>T1</name><distance>oops</distance><heading>0</heading><radius>5</radius></target></object>
  <object t="0.02"><target><name>T1</name><distance>995.5</distance><heading>-10</heading><radius>5</radius></target></object>
</recording>
