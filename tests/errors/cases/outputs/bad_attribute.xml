<?xml version="1.0"?>
<output step="zero" t="0.000000">
  <speed>1.0000</speed>
</output>
