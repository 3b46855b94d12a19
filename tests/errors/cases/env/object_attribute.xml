<?xml version="1.0"?>
<object x="1"><target><distance>100</distance><heading>0</heading></target></object>
