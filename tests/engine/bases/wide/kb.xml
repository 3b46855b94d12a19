<?xml version="1.0"?>
<!-- wide: MARMOT plus a third input and a third class, so that map cells
     read three variables and one class reads a single variable: the
     engine's generic object-map path (tests/engine). -->
<knowledge name="wide">
  <operators tnorm="min" tconorm="max"/>
  <limits max_objects="64"/>
  <classes>
    <class name="target"/>
    <class name="obstacle"/>
    <class name="wall"/>
  </classes>
  <inputs file="robot_input.xml">
    <variable name="distance" source="clearance" min="0" max="4000" unit="mm"/>
    <variable name="heading" source="heading" min="0" max="360" unit="deg" circular="true"/>
    <variable name="size" source="radius" min="0" max="300" unit="mm"/>
  </inputs>
  <outputs file="robot_output.xml">
    <variable name="speed" min="-50" max="600" unit="mm/s" role="speed" default="0" defuzzifier="centroid"/>
    <variable name="phy" min="0" max="360" unit="deg" circular="true" role="direction" default="0" defuzzifier="centroid"/>
    <variable name="jog" min="-30" max="30" unit="deg/s" role="rotation" default="0" defuzzifier="centroid"/>
  </outputs>
  <rules file="rules.xml"/>
</knowledge>
