<?xml version="1.0"?>
<!-- The follower's robot: the paper MARMOT's description (knowledge/marmot_paper/robot.xml, margin 50 mm),
     with the person as an obstacle class too (the envelope keeps the robot
     off the person it follows, and touching the person is a collision).
     MARMOT's robot description: three omniwheels at 120 degrees driven by
     three CiA 402 drives over CANopen. Units: mm, deg, ms; every element is
     documented in docs/robot-format.md. Angles are clockwise from the
     robot's front, like the paper's headings. -->
<robot>
  <name>MARMOT</name>
  <geometry>
    <wheel_radius>50</wheel_radius>
    <centre_distance>200</centre_distance>
    <gear_ratio>16</gear_ratio>
  </geometry>
  <wheels>
    <wheel>
      <name>front</name>
      <angle>0</angle>
      <node_id>1</node_id>
      <positive>clockwise</positive>
    </wheel>
    <wheel>
      <name>rear_right</name>
      <angle>120</angle>
      <node_id>2</node_id>
      <positive>clockwise</positive>
    </wheel>
    <wheel>
      <name>rear_left</name>
      <angle>240</angle>
      <node_id>3</node_id>
      <positive>clockwise</positive>
    </wheel>
  </wheels>
  <drive>
    <!-- 0x60FF target velocity in rpm of the motor shaft -->
    <velocity_unit>rpm</velocity_unit>
  </drive>
  <limits>
    <!-- rim speed of one wheel, mm/s: 1500 mm/s is 4583 rpm at the motor -->
    <wheel_speed>1500</wheel_speed>
    <!-- largest body command accepted, mm/s and deg/s; above is an error -->
    <speed>2000</speed>
    <jog>360</jog>
    <!-- body ramps: mm/s^2, mm/s^2, deg/s^2 -->
    <acceleration>500</acceleration>
    <deceleration>1000</deceleration>
    <angular_acceleration>180</angular_acceleration>
  </limits>
  <timing>
    <!-- the paper's 0.01 s time slice -->
    <control_period>10</control_period>
    <environment_timeout>100</environment_timeout>
  </timing>
  <canopen>
    <bitrate>1000000</bitrate>
    <master_node_id>127</master_node_id>
    <heartbeat>
      <master_period>20</master_period>
      <master_timeout>50</master_timeout>
      <drive_period>50</drive_period>
      <drive_timeout>120</drive_timeout>
      <on_master_lost>
        <nmt>pre-operational</nmt>
        <drive>quick-stop</drive>
      </on_master_lost>
    </heartbeat>
    <sdo_timeout>50</sdo_timeout>
    <sdo_retries>2</sdo_retries>
    <boot_timeout>2000</boot_timeout>
    <enable_timeout>500</enable_timeout>
    <pdo_timeout>30</pdo_timeout>
    <fault_reset>manual</fault_reset>
    <rpdo>
      <cob_id>0x200</cob_id>
      <transmission>1</transmission>
      <map><name>controlword</name><index>0x6040</index><subindex>0</subindex><bits>16</bits></map>
      <map><name>target_velocity</name><index>0x60FF</index><subindex>0</subindex><bits>32</bits></map>
    </rpdo>
    <tpdo>
      <cob_id>0x180</cob_id>
      <transmission>1</transmission>
      <map><name>statusword</name><index>0x6041</index><subindex>0</subindex><bits>16</bits></map>
      <map><name>velocity_actual</name><index>0x606C</index><subindex>0</subindex><bits>32</bits></map>
    </tpdo>
    <startup>
      <sdo><name>modes of operation: profile velocity</name><index>0x6060</index><subindex>0</subindex><size>1</size><value>3</value></sdo>
      <sdo><name>profile acceleration, rpm/s</name><index>0x6083</index><subindex>0</subindex><size>4</size><value>5000</value></sdo>
      <sdo><name>profile deceleration, rpm/s</name><index>0x6084</index><subindex>0</subindex><size>4</size><value>5000</value></sdo>
      <sdo><name>quick stop deceleration, rpm/s</name><index>0x6085</index><subindex>0</subindex><size>4</size><value>10000</value></sdo>
      <sdo><name>quick stop option: ramp, then switch on disabled</name><index>0x605A</index><subindex>0</subindex><size>2</size><value>2</value></sdo>
    </startup>
  </canopen>
  <!-- the safety envelope between inference and the wheels (docs/safety.md):
       the robot's footprint radius, the clearance it keeps, and the classes
       of objects it must never touch. Deceleration: the ramp's (omitted). -->
  <envelope>
    <enabled>true</enabled>
    <robot_radius>250</robot_radius>
    <margin>50</margin>
    <obstacle_class>person</obstacle_class>
    <obstacle_class>obstacle</obstacle_class>
  </envelope>
</robot>
