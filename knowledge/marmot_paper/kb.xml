<?xml version="1.0"?>
<!-- MARMOT: the paper's three-omniwheel robot with two behaviours,
     reach-target and avoid-obstacles (Tampalini and Cassinis, section VI).
     This manifest declares what the paper's files leave implicit: domains,
     what each input reads from an object, the object classes, and how each
     output is defuzzified. The sets and rules stay in the paper's own form. -->
<knowledge name="marmot_paper">
  <operators tnorm="min" tconorm="max"/>
  <limits max_objects="64"/>
  <classes>
    <class name="target"/>
    <class name="obstacle"/>
  </classes>
  <inputs file="robot_input.xml">
    <!-- clearance: centre distance minus the object's radius, so a large
         obstacle is "close" sooner than a small one. The robot's own radius
         (250 mm) is part of the set breakpoints. -->
    <variable name="distance" source="clearance" min="0" max="4000" unit="mm"/>
    <variable name="heading" source="heading" min="0" max="360" unit="deg" circular="true"/>
  </inputs>
  <outputs file="robot_output.xml">
    <!-- speed's domain starts at -50 only so that 'stop' can be a triangle
         centred on 0: its centroid is then exactly 0 mm/s. -->
    <variable name="speed" min="-50" max="600" unit="mm/s" role="speed" default="0" defuzzifier="centroid"/>
    <variable name="phy" min="0" max="360" unit="deg" circular="true" role="direction" default="0" defuzzifier="centroid"/>
    <variable name="jog" min="-30" max="30" unit="deg/s" role="rotation" default="0" defuzzifier="centroid"/>
  </outputs>
  <rules file="rules.xml"/>
  <robot file="robot.xml"/>
</knowledge>
