<!-- RViz on a CoBot: the building, the guide's planned stops, its group and topic, the other
     guides, tf and the base's pose (config/cobot.rviz; its topics are relative, so RViz
     runs in the robot's namespace).

       roslaunch mrtm rviz.launch robot:=cobot2 -->
<launch>
  <arg name="robot" default="cobot1"/>
  <arg name="config" default="$(find mrtm)/config/cobot.rviz"/>
  <node pkg="rviz" type="rviz" name="rviz" ns="$(arg robot)" args="-d $(arg config)"
        output="log"/>
</launch>
