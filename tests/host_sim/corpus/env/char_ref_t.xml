<?xml version="1.0"?>
<recording>
  <object t="&#48;"><target><distance>100</distance><heading>0</heading></target></object>
</recording>
