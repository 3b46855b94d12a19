<?xml version="1.0"?>
<!-- 'small' with a 60 m clearance domain whose sets lie at its far end
     on a 1/16 mm corner: their tables start 118,000 steps from the
     domain's min, beyond a 16-bit region-set base (table format 4) -->
<knowledge name="table_far_into_domain">
  <operators tnorm="min" tconorm="max"/>
  <limits max_objects="8"/>
  <classes>
    <class name="target"/>
    <class name="obstacle"/>
  </classes>
  <inputs file="robot_input.xml">
    <variable name="distance" source="clearance" min="0" max="60000" unit="mm"/>
    <variable name="heading" source="heading" min="0" max="360" unit="deg" circular="true"/>
  </inputs>
  <outputs file="robot_output.xml">
    <variable name="speed" min="-100" max="400" unit="mm/s" role="speed" default="0"/>
    <variable name="phy" min="0" max="360" unit="deg" circular="true" role="direction" default="0"/>
    <variable name="jog" min="-30" max="30" unit="deg/s" role="rotation" default="0" defuzzifier="height"/>
  </outputs>
  <rules file="rules.xml"/>
</knowledge>
