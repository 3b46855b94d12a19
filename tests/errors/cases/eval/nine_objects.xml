<?xml version="1.0"?>
<object>
  <obstacle><distance>500</distance><heading>0</heading></obstacle>
  <obstacle><distance>501</distance><heading>1</heading></obstacle>
  <obstacle><distance>502</distance><heading>2</heading></obstacle>
  <obstacle><distance>503</distance><heading>3</heading></obstacle>
  <obstacle><distance>504</distance><heading>4</heading></obstacle>
  <obstacle><distance>505</distance><heading>5</heading></obstacle>
  <obstacle><distance>506</distance><heading>6</heading></obstacle>
  <obstacle><distance>507</distance><heading>7</heading></obstacle>
  <obstacle><distance>508</distance><heading>8</heading></obstacle>
</object>
