<scenario name="reach">
<robot x="0" y="0" radius="100"/>
<target x="0" y="5000" radius="5"/>
<reach_distance>200000</reach_distance>
</scenario>
