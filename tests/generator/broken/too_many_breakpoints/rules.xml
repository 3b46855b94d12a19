<?xml version="1.0"?>
<!-- one variable whose 64 sets have 256 distinct breakpoints: one more
     than the runtime can count (rb_invar_t.n_knots is 8 bits). The rule that
     names them all is an <or> of eight <or>s of 8, within the program
     stack's 16 entries (a flat <or> of 64 would need 64). -->
<rules>
  <behaviour name="seek">
    <rule><speed>stop</speed><phy>N</phy><jog>left</jog>
      <or><or><target>s0</target><target>s1</target><target>s2</target><target>s3</target><target>s4</target><target>s5</target><target>s6</target><target>s7</target></or><or><target>s8</target><target>s9</target><target>s10</target><target>s11</target><target>s12</target><target>s13</target><target>s14</target><target>s15</target></or><or><target>s16</target><target>s17</target><target>s18</target><target>s19</target><target>s20</target><target>s21</target><target>s22</target><target>s23</target></or><or><target>s24</target><target>s25</target><target>s26</target><target>s27</target><target>s28</target><target>s29</target><target>s30</target><target>s31</target></or><or><target>s32</target><target>s33</target><target>s34</target><target>s35</target><target>s36</target><target>s37</target><target>s38</target><target>s39</target></or><or><target>s40</target><target>s41</target><target>s42</target><target>s43</target><target>s44</target><target>s45</target><target>s46</target><target>s47</target></or><or><target>s48</target><target>s49</target><target>s50</target><target>s51</target><target>s52</target><target>s53</target><target>s54</target><target>s55</target></or><or><target>s56</target><target>s57</target><target>s58</target><target>s59</target><target>s60</target><target>s61</target><target>s62</target><target>s63</target></or></or></rule>
    <rule><speed>slow</speed><phy>NE</phy><jog>zero</jog>
      <target>s0</target></rule>
    <rule><speed>fast</speed><phy>E</phy><jog>right</jog>
      <target>s0</target></rule>
    <rule><speed>stop</speed><phy>S</phy><jog>left</jog>
      <target>s0</target></rule>
    <rule><speed>slow</speed><phy>W</phy><jog>zero</jog>
      <target>s0</target></rule>
    <rule><speed>fast</speed><phy>NW</phy><jog>right</jog>
      <target>s0</target></rule>
  </behaviour>
</rules>
