<?xml version="1.0"?>
<outputs kb="marmot">
<output step="0" t="0.000000">
  <speed>1.0000</speed>
