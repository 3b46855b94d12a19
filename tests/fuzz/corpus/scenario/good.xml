<?xml version="1.0"?>
<scenario name="good">
  <robot x="0" y="0" heading="90" radius="250"/>
  <target name="T1" x="0" y="999" radius="5" vx="10" vy="-20"/>
  <obstacle name="O1" x="300" y="600" radius="60"/>
  <obstacle name="O2" x="-500" y="600" radius="80">
    <waypoint t="2" x="500" y="600"/>
    <waypoint t="4" x="500" y="1600"/>
  </obstacle>
  <time_slice>0.10</time_slice>
  <timeout_loops>33</timeout_loops>
  <reach_distance>40</reach_distance>
</scenario>
