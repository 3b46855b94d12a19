<scenario name="child">
<robot x="0" y="0" radius="100"/>
<target x="0" y="5000" radius="5"/>
<obstacle x="1000" y="0" radius="10"><corner/></obstacle>
</scenario>
