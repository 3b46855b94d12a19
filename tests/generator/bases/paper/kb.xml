<?xml version="1.0"?>
<!-- 'paper': the sets and the rule of the paper's Tables II and III, verbatim
     (test_gen_paper.py checks that the files still hold them). The paper
     leaves "..." for the other sets; they are filled in here. -->
<knowledge name="paper">
  <classes>
    <class name="target"/>
    <class name="obstacle"/>
  </classes>
  <inputs file="robot_input.xml">
    <variable name="distance" source="clearance" min="0" max="1000" unit="mm"/>
    <variable name="heading" source="heading" min="0" max="360" unit="deg" circular="true"/>
  </inputs>
  <outputs file="robot_output.xml">
    <variable name="speed" min="-50" max="500" unit="mm/s" role="speed" default="0"/>
    <variable name="phy" min="0" max="360" unit="deg" circular="true" role="direction" default="0"/>
    <variable name="jog" min="-30" max="30" unit="deg/s" role="rotation" default="0"/>
  </outputs>
  <rules file="rules.xml"/>
</knowledge>
