<?xml version="1.0"?>
<object>
  <target>
    <distance>350.5</heading>
  </target>
</object>
