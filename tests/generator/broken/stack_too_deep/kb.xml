<?xml version="1.0"?>
<!-- 'small': the hand-computable base of tests/generator/test_gen_eval.py.
     Every breakpoint is a whole number, so Q4 inputs hit them exactly and
     every expected value in the tests is computed by hand from the closed
     forms of generator/robutt_gen/reference.py. No <robot>: only the
     inference tables are generated. -->
<knowledge name="small">
  <operators tnorm="min" tconorm="max"/>
  <limits max_objects="8"/>
  <classes>
    <class name="target"/>
    <class name="obstacle"/>
  </classes>
  <inputs file="robot_input.xml">
    <variable name="distance" source="clearance" min="0" max="1000" unit="mm"/>
    <variable name="heading" source="heading" min="0" max="360" unit="deg" circular="true"/>
  </inputs>
  <outputs file="robot_output.xml">
    <variable name="speed" min="-100" max="400" unit="mm/s" role="speed" default="0"/>
    <variable name="phy" min="0" max="360" unit="deg" circular="true" role="direction" default="0"/>
    <variable name="jog" min="-30" max="30" unit="deg/s" role="rotation" default="0" defuzzifier="height"/>
  </outputs>
  <rules file="rules.xml"/>
</knowledge>
