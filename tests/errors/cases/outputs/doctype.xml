<?xml version="1.0"?>
<!DOCTYPE outputs [<!ENTITY x "1">]>
<outputs/>
