<?xml version="1.0"?>
<!-- Nested no more than 4 levels, but deeper than robutt-sim's program
     stack (16 entries): a flat <or> of 17 predicates needs 17; the
     trigger's <and> of a cell and 16 <not> needs 17, and as the second
     operand of an <or>, 18. -->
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
      <or><target>close</target><target>close</target><target>close</target><target>close</target><target>close</target><target>close</target><target>close</target><target>close</target><target>close</target><target>close</target><target>close</target><target>close</target><target>close</target><target>close</target><target>close</target><target>close</target><target>close</target></or></rule>
  </behaviour>
  <behaviour name="avoid" weight="1">
    <trigger threshold="0.5" hysteresis="0.25">
      <or><obstacle>close</obstacle><and><obstacle>close</obstacle><not><obstacle>N</obstacle></not><not><obstacle>N</obstacle></not><not><obstacle>N</obstacle></not><not><obstacle>N</obstacle></not><not><obstacle>N</obstacle></not><not><obstacle>N</obstacle></not><not><obstacle>N</obstacle></not><not><obstacle>N</obstacle></not><not><obstacle>N</obstacle></not><not><obstacle>N</obstacle></not><not><obstacle>N</obstacle></not><not><obstacle>N</obstacle></not><not><obstacle>N</obstacle></not><not><obstacle>N</obstacle></not><not><obstacle>N</obstacle></not><not><obstacle>N</obstacle></not></and></or></trigger>
    <rule><speed>slow</speed><phy>S</phy><jog>zero</jog>
      <and><obstacle>close</obstacle><obstacle>N</obstacle></and></rule>
    <rule><speed>slow</speed><phy>E</phy><jog>zero</jog>
      <and><obstacle>close</obstacle><obstacle>NW</obstacle></and></rule>
  </behaviour>
</rules>
