<?xml version="1.0"?>
<object>
  <obstacle><distance>100</distance><heading>0</heading><radius>5</radius></obstacle>
  <obstacle><distance>101</distance><heading>0</heading><radius>5</radius></obstacle>
  <obstacle><distance>102</distance><heading>0</heading><radius>5</radius></obstacle>
  <obstacle><distance>103</distance><heading>0</heading><radius>5</radius></obstacle>
  <obstacle><distance>104</distance><heading>0</heading><radius>5</radius></obstacle>
</object>
