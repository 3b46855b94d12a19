<?xml version="1.0"?>
<!-- Two posts with a gap 77 mm wider than MARMOT between them, the target
     beyond (the two obstacles of robutt-sweep's clutter field 222 of seed 7
     that held MARMOT). It drives into the gap, and there both posts are
     in contact range (about 27 mm of rim gap each side): every direction
     within 90 degrees of either is blocked, and each of keep_clear's pushes
     runs into the other post. Until round 7 no rule fired and MARMOT,
     unsure, stood there until the time-out; keep_clear's slide, along the
     pair on the target's side, takes it through (docs/navigation.md,
     *Round 7*; tests/host_sim/test_scenarios_knowledge_alone.py). -->
<scenario name="squeeze">
  <description>two posts 785 mm apart (centres), a gap 77 mm wider than MARMOT, the target 3.8 m away beyond them</description>
  <robot x="0" y="0" heading="0" radius="250"/>
  <target name="T1" x="1045" y="3688" radius="5"/>
  <obstacle name="O3" x="-36" y="1929" radius="82"/>
  <obstacle name="O6" x="747" y="1868" radius="126"/>
  <time_slice>0.01</time_slice>
  <timeout_loops>1500</timeout_loops>
  <reach_distance>50</reach_distance>
</scenario>
