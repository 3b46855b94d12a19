<?xml version="1.0"?>
<robot_input>
  <distance>
    <close><type>trapeze</type><a>0</a><b>0</b><c>100</c><d>300</d></close>
    <far><type>trapeze</type><a>100</a><b>300</b><c>1000</c><d>1000</d></far>
  </distance>
  <heading>
    <N><type>untrapeze</type><a>0</a><b>45</b><c>315</c><d>360</d></N>
    <NE><type>triangle</type><a>0</a><b>45</b><c>90</c></NE>
    <E><type>triangle</type><a>45</a><b>90</b><c>135</c></E>
    <S><type>trapeze</type><a>90</a><b>135</b><c>225</c><d>270</d></S>
    <W><type>triangle</type><a>225</a><b>270</b><c>315</c></W>
    <NW><type>triangle</type><a>270</a><b>315</b><c>360</c></NW>
  </heading>
</robot_input>
