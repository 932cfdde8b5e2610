<!-- The nodes of the graph (real time by default, or lockstep), for a ROS 2 install that
     has the launch tools: ros2 launch heli_bringup heli.launch.xml scenario:=hover
     [sensing:=estimated] [view:=true] (estimated: the navigation node too, the
     controllers fly on its estimate; view: the live view, a Foxglove WebSocket on
     ws://127.0.0.1:8765).
     Every node reads its defaults from the installed config; -p and params files go on
     top as usual. The heli command does not use this file: it starts the nodes itself
     (launch is not on PyPI). -->
<launch>
  <arg name="scenario" default="slalom"/>
  <arg name="lockstep" default="false"/>
  <arg name="sensing" default="ideal"/>
  <arg name="view" default="false"/>
  <node pkg="heli_view" exec="view_node" name="heli_view" if="$(var view)">
    <param name="scenario" value="$(var scenario)"/>
  </node>
  <node pkg="heli_traj" exec="traj_node" name="heli_traj">
    <param name="scenario" value="$(var scenario)"/>
    <param name="lockstep" value="$(var lockstep)"/>
    <param name="sensing" value="$(var sensing)"/>
  </node>
  <node pkg="heli_slow_ctrl" exec="slow_node" name="heli_slow_ctrl">
    <param name="scenario" value="$(var scenario)"/>
    <param name="lockstep" value="$(var lockstep)"/>
    <param name="sensing" value="$(var sensing)"/>
  </node>
  <node pkg="heli_fast_ctrl" exec="fast_node" name="heli_fast_ctrl">
    <param name="scenario" value="$(var scenario)"/>
    <param name="lockstep" value="$(var lockstep)"/>
    <param name="sensing" value="$(var sensing)"/>
  </node>
  <node pkg="heli_nav" exec="nav_node" name="heli_nav"
        if="$(eval '\'$(var sensing)\' == \'estimated\'')">
    <param name="scenario" value="$(var scenario)"/>
    <param name="lockstep" value="$(var lockstep)"/>
    <param name="sensing" value="$(var sensing)"/>
  </node>
  <node pkg="heli_plant" exec="plant_node" name="heli_plant">
    <param name="scenario" value="$(var scenario)"/>
    <param name="lockstep" value="$(var lockstep)"/>
    <param name="sensing" value="$(var sensing)"/>
  </node>
</launch>
