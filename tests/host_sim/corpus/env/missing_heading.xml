<?xml version="1.0"?>
<object>
  <obstacle>
    <name>O1</name>
    <distance>10</distance>
    <radius>5</radius>
  </obstacle>
</object>
