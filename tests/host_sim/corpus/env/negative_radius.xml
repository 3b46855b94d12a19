<?xml version="1.0"?>
<object>
  <obstacle>
    <distance>100</distance>
    <heading>0</heading>
    <radius>-0.5</radius>
  </obstacle>
</object>
