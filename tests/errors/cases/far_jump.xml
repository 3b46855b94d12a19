<?xml version="1.0"?>
<!-- tests/errors/cases/cli.txt: a jump past the replay limit of simulated time -->
<recording>
  <object t="0.1"><target><distance>999</distance><heading>10</heading></target></object>
  <object t="1000000"><target><distance>999</distance><heading>10</heading></target></object>
</recording>
