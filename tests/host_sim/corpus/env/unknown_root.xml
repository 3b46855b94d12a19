<?xml version="1.0"?>
<objects>
  <target><distance>1</distance><heading>0</heading><radius>5</radius></target>
</objects>
