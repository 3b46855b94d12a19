<?xml version="1.0"?>
<scenario name="x">
  <target name="T1" x="0" y="999" radius="5"/>
</scenario>
