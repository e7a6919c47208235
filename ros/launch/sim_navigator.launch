<!-- The whole closed loop through ROS on any CPU: robohop_sim (the
     simulator as a robot) + robohop_navigator, on a map of that world's
     teach run (robohop_teach_bag + `robohop map with its bag option`, README "ROS").
       roslaunch robohop_ros sim_navigator.launch map:=teach1.db seed:=1 goal_nodes:="[120, 121]"
     then set or change the goal with the ~set_goal service. -->
<launch>
  <arg name="map" />
  <arg name="seed" default="1" />
  <arg name="mode" default="continuous" />
  <arg name="rate" default="5.0" />
  <arg name="sync" default="false" />
  <arg name="goal_nodes" default="[]" />
  <arg name="image_timeout" default="1.0" />

  <node pkg="robohop_ros" type="robohop_sim" name="robohop_sim" output="screen" required="true">
    <param name="seed" value="$(arg seed)" />
    <param name="rate" value="$(arg rate)" />
    <param name="sync" value="$(arg sync)" />
    <remap from="image" to="/camera/image" />
  </node>

  <node pkg="robohop_ros" type="robohop_navigator" name="robohop_navigator" output="screen" required="true">
    <param name="map" value="$(arg map)" />
    <param name="mode" value="$(arg mode)" />
    <param name="image_timeout" value="$(arg image_timeout)" />
    <rosparam param="goal_nodes" subst_value="true">$(arg goal_nodes)</rosparam>
    <remap from="image" to="/camera/image" />
  </node>
</launch>
