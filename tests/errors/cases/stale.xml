<?xml version="1.0"?>
<!-- tests/errors/cases/cli.txt: 2.9 s without a snapshot, the master latches ENV_STALE -->
<recording>
  <object t="0.1"><target><distance>999</distance><heading>10</heading></target></object>
  <object t="3.0"><target><distance>999</distance><heading>10</heading></target></object>
</recording>
