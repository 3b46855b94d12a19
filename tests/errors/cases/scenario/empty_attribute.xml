<scenario name="empty">
<robot x="" y="0" radius="100"/>
<target x="0" y="5000" radius="5"/>
</scenario>
