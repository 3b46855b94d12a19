<?xml version="1.0"?>
<outputs>
  <scenario name="x"/>
</outputs>
