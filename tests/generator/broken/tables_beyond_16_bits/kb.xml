<?xml version="1.0"?>
<!-- ten distance sets of ten shapes, each with a table of up to 4,001
     entries on a 1 mm step: 39,633 entries in all, more than the 32,767
     that a 16-bit region-set base reads (table format 4) -->
<knowledge name="tables_beyond_16_bits">
  <operators tnorm="min" tconorm="max"/>
  <limits max_objects="8" resolution="4096"/>
  <classes>
    <class name="target"/>
    <class name="obstacle"/>
  </classes>
  <inputs file="robot_input.xml">
    <variable name="distance" source="clearance" min="0" max="4000" unit="mm"/>
    <variable name="heading" source="heading" min="0" max="360" unit="deg" circular="true"/>
  </inputs>
  <outputs file="robot_output.xml">
    <variable name="speed" min="-100" max="400" unit="mm/s" role="speed" default="0"/>
    <variable name="phy" min="0" max="360" unit="deg" circular="true" role="direction" default="0"/>
    <variable name="jog" min="-30" max="30" unit="deg/s" role="rotation" default="0" defuzzifier="height"/>
  </outputs>
  <rules file="rules.xml"/>
</knowledge>
