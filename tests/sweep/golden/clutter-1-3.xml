<?xml version="1.0"?>
<scenario name="clutter-1-3">
  <description>robutt-sweep family clutter, seed 1, index 3: target 3560 mm at 90 deg, 9 obstacles (4 moving)</description>
  <robot x="0" y="0" heading="0" radius="250"/>
  <target name="T1" x="3560" y="2" radius="5"/>
  <obstacle name="O1" x="3386" y="559" radius="41"/>
  <obstacle name="O2" x="3511" y="-727" radius="132" vx="-169" vy="34"/>
  <obstacle name="O3" x="1748" y="139" radius="93"/>
  <obstacle name="O4" x="1636" y="-819" radius="119" vx="69" vy="-76"/>
  <obstacle name="O5" x="497" y="815" radius="88"/>
  <obstacle name="O6" x="933" y="-237" radius="102"/>
  <obstacle name="O7" x="2739" y="-146" radius="116" vx="56" vy="16"/>
  <obstacle name="O8" x="26" y="-617" radius="59"/>
  <obstacle name="O9" x="2190" y="869" radius="77" vx="70" vy="26"/>
  <time_slice>0.01</time_slice>
  <timeout_loops>1500</timeout_loops>
  <reach_distance>50</reach_distance>
</scenario>
