<?xml version="1.0"?>
<recording>
  <object t="soon"><target><distance>100</distance><heading>0</heading><radius>5</radius></target></object>
</recording>
