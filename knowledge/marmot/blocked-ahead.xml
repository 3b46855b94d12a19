<?xml version="1.0"?>
<!-- A post straight in line with the target and two more 600 mm off either
     side of the way past it (robutt-sweep's clutter field 326 of seed 7,
     whole). MARMOT comes to about 110 mm of the middle post's rim: every
     candidate's way, the target and the detours up to 90 degrees either
     side, is then blocked by one of the three, and keep_clear, for a post
     only partly about to touch, weighs under min_activation. Until round 8
     no rule fired there (loop 527 on) and MARMOT, unsure, stood for good;
     back_off drives it away from the target until a detour is free again
     and it gets round (docs/navigation.md, *Round 8*;
     tests/host_sim/test_scenarios_knowledge_alone.py). -->
<scenario name="blocked-ahead">
  <description>a post in line with the target 2.7 m away, two more 600 mm off either side of the way past it</description>
  <robot x="0" y="0" heading="0" radius="250"/>
  <target name="T1" x="222" y="-2704" radius="5"/>
  <obstacle name="O1" x="848" y="-714" radius="120"/>
  <obstacle name="O2" x="155" y="-1002" radius="123"/>
  <obstacle name="O3" x="534" y="-1739" radius="67"/>
  <obstacle name="O4" x="14" y="-2174" radius="88"/>
  <obstacle name="O5" x="-704" y="-2058" radius="46"/>
  <time_slice>0.01</time_slice>
  <timeout_loops>3000</timeout_loops>
  <reach_distance>50</reach_distance>
</scenario>
