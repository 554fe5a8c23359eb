<?xml version='1.0' encoding='UTF-8'?>
<root>
 <tabbed_widget name="Main Window" parent="main_window">
  <Tab containers="1" tab_name="occupant_node">
   <Container>
    <DockSplitter orientation="-" sizes="0.1429;0.1429;0.1429;0.1429;0.1429;0.1429;0.1429" count="7">
     <DockArea name="Head and trunk vertical acceleration (m/s^2)">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="1" top="1" bottom="-1"/>
       <limitY/>
       <curve name="/occupant/head/accel/accel/linear/z" color="#1f77b4"/>
       <curve name="/occupant/trunk/accel/accel/linear/z" color="#d62728"/>
      </plot>
     </DockArea>
     <DockArea name="Head and trunk fore-aft acceleration (m/s^2)">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="1" top="1" bottom="-1"/>
       <limitY/>
       <curve name="/occupant/head/accel/accel/linear/x" color="#1f77b4"/>
       <curve name="/occupant/trunk/accel/accel/linear/x" color="#d62728"/>
      </plot>
     </DockArea>
     <DockArea name="Running r.m.s., vertical (m/s^2)">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="1" top="1" bottom="-1"/>
       <limitY/>
       <curve name="/comfort/floor/running_rms/vector/z" color="#1f77b4"/>
       <curve name="/comfort/head/running_rms/vector/z" color="#d62728"/>
       <curve name="/comfort/trunk/running_rms/vector/z" color="#2ca02c"/>
      </plot>
     </DockArea>
     <DockArea name="Floor exposure (m/s^2)">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="1" top="1" bottom="-1"/>
       <limitY/>
       <curve name="/comfort/floor/exposure/vector/x" color="#1f77b4"/>
       <curve name="/comfort/floor/exposure/vector/y" color="#d62728"/>
       <curve name="/comfort/floor/exposure/vector/z" color="#2ca02c"/>
      </plot>
     </DockArea>
     <DockArea name="VDV (m/s^1.75)">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="1" top="1" bottom="-1"/>
       <limitY/>
       <curve name="/comfort/floor/vdv/vector/z" color="#1f77b4"/>
       <curve name="/comfort/head/vdv/vector/z" color="#d62728"/>
      </plot>
     </DockArea>
     <DockArea name="Live STH peak">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="1" top="1" bottom="-1"/>
       <limitY/>
       <curve name="/occupant/sth/peak/vector/x" color="#1f77b4"/>
       <curve name="/occupant/sth/peak/vector/y" color="#d62728"/>
       <curve name="/occupant/sth/peak/vector/z" color="#2ca02c"/>
      </plot>
     </DockArea>
     <DockArea name="Joint coordinates">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="1" top="1" bottom="-1"/>
       <limitY/>
       <curve name="/occupant/joint_states/hip_vertical/position" color="#1f77b4"/>
       <curve name="/occupant/joint_states/trunk_angle/position" color="#d62728"/>
       <curve name="/occupant/joint_states/head_angle/position" color="#2ca02c"/>
      </plot>
     </DockArea>
    </DockSplitter>
   </Container>
  </Tab>
  <currentTabIndex index="0"/>
 </tabbed_widget>
 <use_relative_time_offset enabled="1"/>
 <Plugins>
  <plugin ID="ROS2 Topic Subscriber">
   <use_header_stamp value="true"/>
   <discard_large_arrays value="true"/>
   <max_array_size value="500"/>
   <selected_topics>
    <topic name="/comfort/floor/exposure"/>
    <topic name="/comfort/floor/running_rms"/>
    <topic name="/comfort/floor/vdv"/>
    <topic name="/comfort/head/running_rms"/>
    <topic name="/comfort/head/vdv"/>
    <topic name="/comfort/trunk/running_rms"/>
    <topic name="/occupant/head/accel"/>
    <topic name="/occupant/joint_states"/>
    <topic name="/occupant/sth/peak"/>
    <topic name="/occupant/trunk/accel"/>
   </selected_topics>
  </plugin>
  <plugin ID="DataLoad ROS2 bags">
   <use_header_stamp value="true"/>
   <discard_large_arrays value="true"/>
   <max_array_size value="500"/>
  </plugin>
 </Plugins>
 <customMathEquations/>
 <snippets/>
</root>
