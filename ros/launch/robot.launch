<!-- robohop_navigator on a real robot: remap its image and command topics
     to the robot's (raw sensor_msgs/Image, or CompressedImage with
     compressed:=true, which subscribes IMAGE/compressed).
       roslaunch robohop_ros robot.launch map:=office.db image:=/camera/color/image_raw cmd_vel:=/mobile_base/cmd_vel
     Watch ~status and ~annotated (rqt_image_view); set goals with ~set_goal. -->
<launch>
  <arg name="map" />
  <arg name="image" default="/camera/image_raw" />
  <arg name="compressed" default="false" />
  <arg name="cmd_vel" default="/cmd_vel" />
  <arg name="mode" default="continuous" />
  <arg name="image_timeout" default="0.5" />
  <arg name="forward_speed" default="0.3" />
  <arg name="clip_model" default="" />

  <node pkg="robohop_ros" type="robohop_navigator" name="robohop_navigator" output="screen">
    <param name="map" value="$(arg map)" />
    <param name="mode" value="$(arg mode)" />
    <param name="compressed" value="$(arg compressed)" />
    <param name="image_timeout" value="$(arg image_timeout)" />
    <param name="clip_model" value="$(arg clip_model)" />
    <param name="continuous/forward_speed" value="$(arg forward_speed)" />
    <param name="discrete/forward_speed" value="$(arg forward_speed)" />
    <remap from="image" to="$(arg image)" />
    <remap from="cmd_vel" to="$(arg cmd_vel)" />
  </node>
</launch>
