<?xml version="1.0"?>
<!-- follower: MARMOT's robot following a person (issue 22's task kind
     "follow", host_sim/scenarios/follow-person.xml). The paper MARMOT's knowledge
     with the target class renamed `person` and its distance sets moved out
     so that the robot trails 1.0 to 2.2 m behind: it stops inside 0.9 m,
     creeps up to 1.6 m, matches a walking pace around 1.6 to 1.9 m and
     hurries beyond. Nothing in the simulator knows the class names: the
     scenario names its goal (<goal object=... task="follow">) and robot.xml
     lists the obstacle classes. -->
<knowledge name="follower">
  <operators tnorm="min" tconorm="max"/>
  <!-- max_objects 56, the default MARMOT's: the board's firmware, built
       with it, takes a downloaded image within its counts (rb_config.h) -->
  <limits max_objects="56"/>
  <classes>
    <class name="person"/>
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
