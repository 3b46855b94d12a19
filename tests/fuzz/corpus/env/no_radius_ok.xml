<?xml version="1.0"?>
<object>
  <obstacle><name>O1</name><distance>10</distance><heading>90</heading></obstacle>
</object>
