<?xml version="1.0"?>
<object>
  <target><name>T1</name><distance>2500</distance><heading>180</heading><radius>5</radius></target>
  <obstacle><name>O1</name><distance>360</distance><heading>37</heading><radius>11</radius></obstacle>
  <obstacle><name>O2</name><distance>420</distance><heading>74</heading><radius>12</radius></obstacle>
  <obstacle><name>O3</name><distance>480</distance><heading>111</heading><radius>13</radius></obstacle>
  <obstacle><name>O4</name><distance>540</distance><heading>148</heading><radius>14</radius></obstacle>
  <obstacle><name>O5</name><distance>600</distance><heading>185</heading><radius>15</radius></obstacle>
  <obstacle><name>O6</name><distance>660</distance><heading>222</heading><radius>16</radius></obstacle>
  <obstacle><name>O7</name><distance>720</distance><heading>259</heading><radius>17</radius></obstacle>
  <obstacle><name>O8</name><distance>780</distance><heading>296</heading><radius>18</radius></obstacle>
  <obstacle><name>O9</name><distance>840</distance><heading>333</heading><radius>19</radius></obstacle>
</object>
