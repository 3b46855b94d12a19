<?xml version="1.0"?>
<recording>
  <object t="&#49;"><target><distance>100</distance><heading>0</heading></target></object>
</recording>
