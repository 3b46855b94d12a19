<?xml version="1.0"?>
<object>
  <targt><distance>100</distance><heading>0</heading></targt>
</object>
