<?xml version="1.0"?>
<output step="0" t="0.000000">
  <rules_evaluated>many</rules_evaluated>
</output>
