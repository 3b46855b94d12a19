<?xml version="1.0"?>
<object>
  <target><name>T1</name><distance>1500</distance><heading>90</heading><radius>5</radius></target>
  <obstacle><name>O1</name><distance>400</distance><heading>355</heading><radius>30</radius></obstacle>
</object>
