<?xml version="1.0"?>
<!DOCTYPE scenario SYSTEM "file:///etc/passwd">
<scenario name="x"/>
