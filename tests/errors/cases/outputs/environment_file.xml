<?xml version="1.0"?>
<object><target><distance>1</distance><heading>0</heading></target></object>
