<?xml version="1.0"?>
<recording>
</recording>
