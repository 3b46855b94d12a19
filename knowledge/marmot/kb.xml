<?xml version="1.0"?>
<!-- MARMOT: the paper's three-omniwheel robot (Tampalini and Cassinis,
     section VI): reach-target and detour behaviours in competition
     (docs/navigation.md; sets and rules written by tools/make_marmot_kb.py).
     This manifest declares what the paper's files leave implicit: domains,
     what each input reads from an object, the object classes, and how each
     output is defuzzified. The sets and rules stay in the paper's own form. -->
<knowledge name="marmot">
  <operators tnorm="min" tconorm="max"/>
  <!-- min_activation 0.104 (default 0.0625): below it an output is unsure
       and MARMOT stops. Chosen in round 6 to keep every output's error
       bound under 0.5 % of its range, when the bound grew with the longest
       program; since round 8 it follows the operators (min and max are
       exact): 0.069 / 0.060 / 0.099 %. 0.07 and 0.0625 reached no more on
       the tuning fields, so it stays (docs/navigation.md, *Round 8*) -->
  <!-- max_objects 56, not 64: 8 objects fewer free 456 B of RAM, which the
       board lacks beside the knowledge download (docs/navigation.md, *Cost*);
       the agreement test's environments hold up to 51 objects -->
  <limits max_objects="56" min_activation="0.104"/>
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
    <variable name="jog" min="-80" max="80" unit="deg/s" role="rotation" default="0" defuzzifier="centroid"/>
  </outputs>
  <rules file="rules.xml"/>
  <robot file="robot.xml"/>
</knowledge>
