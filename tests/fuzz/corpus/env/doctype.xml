<?xml version="1.0"?>
<!DOCTYPE object [ <!ENTITY a "aaaaaaaaaa"> ]>
<object><target><distance>&a;</distance><heading>0</heading><radius>5</radius></target></object>
