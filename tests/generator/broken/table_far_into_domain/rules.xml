<?xml version="1.0"?>
<!-- seek: always on (no trigger), weight 0.5; avoid: triggered by a close
     obstacle (threshold 0.5, hysteresis 0.25), weight 1. -->
<rules>
  <blending desirability="scale" arbitration="cooperative"/>
  <behaviour name="seek" weight="0.5">
    <rule><speed>fast</speed><phy>N</phy><jog>zero</jog>
      <and><target>far</target><target>N</target></and></rule>
    <rule><speed>fast</speed><phy>NE</phy><jog>right</jog>
      <and><target>far</target><target>NE</target></and></rule>
    <rule><speed>fast</speed><phy>NW</phy><jog>left</jog>
      <and><target>far</target><target>NW</target></and></rule>
    <rule><speed>slow</speed><phy>E</phy><jog>right</jog>
      <and><target>far</target><target>E</target></and></rule>
    <rule><speed>slow</speed><phy>W</phy><jog>left</jog>
      <and><target>far</target><target>W</target></and></rule>
    <rule><speed>slow</speed><phy>S</phy><jog>zero</jog>
      <and><target>far</target><target>S</target></and></rule>
    <rule><speed>stop</speed><jog>zero</jog>
      <target>close</target></rule>
  </behaviour>
  <behaviour name="avoid" weight="1">
    <trigger threshold="0.5" hysteresis="0.25"><obstacle>close</obstacle></trigger>
    <rule><speed>slow</speed><phy>S</phy><jog>zero</jog>
      <and><obstacle>close</obstacle><obstacle>N</obstacle></and></rule>
    <rule><speed>slow</speed><phy>E</phy><jog>zero</jog>
      <and><obstacle>close</obstacle><obstacle>NW</obstacle></and></rule>
  </behaviour>
</rules>
