<?xml version="1.0"?>
<rules>
<behaviour name="reach_target">
<rule>
  <speed>stop</speed>
  <jog>zero</jog>
  <phy>N</phy>
  <and>
    <target>close</target>
    <target>N</target>
  </and>
</rule>
<!-- section IV's example: IF (Target in N AND Target in far AND NOT
     (Obstacle in N)) THEN (Speed in mid AND Phy in N AND Jog in zero) -->
<rule>
  <speed>mid</speed>
  <phy>N</phy>
  <jog>zero</jog>
  <and>
    <target>N</target>
    <target>far</target>
    <not><obstacle>N</obstacle></not>
  </and>
</rule>
</behaviour>
</rules>
