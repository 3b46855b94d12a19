<?xml version="1.0"?>
<!-- golden CAN log scenario: target only, 3 loops of 0.01 s (docs/host-sim.md) -->
<scenario name="golden-short">
  <robot x="0" y="0" heading="0" radius="250"/>
  <target name="T1" x="0" y="999" radius="5"/>
  <time_slice>0.01</time_slice>
  <timeout_loops>3</timeout_loops>
  <reach_distance>50</reach_distance>
</scenario>
