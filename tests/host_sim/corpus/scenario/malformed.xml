<?xml version="1.0"?>
<scenario name="x">
  <robot x="0" y="0" radius="250">
</scenario>
