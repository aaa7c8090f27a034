<!-- One CoBot in namespace $(arg robot): its simulated base (or, with sim:=false, a real
     robot's navigation stack serving move_base), behaviours, speech, MRTM and tour guide.

       roslaunch mrtm cobot.launch robot:=cobot2
       roslaunch mrtm cobot.launch robot:=cobot1 guide:=false          (no tour guide)
       roslaunch mrtm cobot.launch sim:=false move_base:=/nav/move_base pose:=/nav/pose
       roslaunch mrtm cobot.launch bag:=/tmp/cobot1.bag                 (record a bag)
       roslaunch mrtm cobot.launch rviz:=true                           (and look at it)

     Starts a master when none runs at ROS_MASTER_URI. The nodes' private parameters come
     from $(arg params) (rosparam load, into the robot's namespace), the rest from the args. -->
<launch>
  <arg name="robot" default="cobot1" doc="robot id: namespace, frame prefix, team-bus name"/>
  <arg name="config" default="$(find mrtm)/config/$(arg robot).yaml" doc="bridge config YAML"/>
  <arg name="params" default="$(find mrtm)/config/cobot_params.yaml"
       doc="the nodes' private parameters (rosparam YAML)"/>
  <arg name="content" default="$(find mrtm)/ontologies/examples/robotics_tour.ttl"
       doc="Turtle file with the building's content"/>
  <arg name="topics" default="[research, people]" doc="topics this guide knows (YAML list)"/>
  <arg name="strategy" default=""
       doc="a registered matching strategy (empty: mrtm.tour.GuideSettings' default)"/>
  <arg name="start_place" default="Elevator-1"/>
  <arg name="time_scale" default="1.0" doc="simulated seconds per wall second"/>
  <arg name="guide" default="true" doc="start the tour guide"/>
  <arg name="speech" default="true" doc="start the CoBot's own speech node"/>
  <arg name="sim" default="true" doc="start the simulated base"/>
  <arg name="move_base" default="move_base" doc="the navigation action the robot is driven through"/>
  <arg name="pose" default="pose" doc="where the robot is (geometry_msgs/PoseStamped in map)"/>
  <arg name="group" default="" doc="YAML of the guide's starting group"/>
  <arg name="answers" default="" doc="YAML of what visitors joining later answer"/>
  <arg name="bag" default="" doc="record tf, pose, odometry, state, diagnostics and the
       guide's path into this bag file (rosbag record)"/>
  <arg name="pose_topic" value="$(eval pose if pose[:1] == '/' else '/' + robot + '/' + pose)"/>
  <arg name="rviz" default="false" doc="open RViz on this robot (config/cobot.rviz)"/>
  <arg name="output" default="screen"/>

  <group ns="$(arg robot)">
    <rosparam command="load" file="$(arg params)"/>

    <node pkg="mrtm" type="base" name="base" output="$(arg output)" if="$(arg sim)">
      <param name="robot" value="$(arg robot)"/>
      <param name="start_place" value="$(arg start_place)"/>
      <param name="time_scale" value="$(arg time_scale)"/>
      <remap from="move_base" to="$(arg move_base)"/>
      <remap from="pose" to="$(arg pose)"/>
    </node>

    <node pkg="mrtm" type="behaviours" name="behaviours" output="$(arg output)">
      <param name="robot" value="$(arg robot)"/>
      <param name="start_place" value="$(arg start_place)"/>
      <param name="time_scale" value="$(arg time_scale)"/>
      <remap from="move_base" to="$(arg move_base)"/>
      <remap from="pose" to="$(arg pose)"/>
    </node>

    <node pkg="mrtm" type="speech" name="speech" output="$(arg output)" if="$(arg speech)">
      <param name="config" value="$(arg config)"/>
    </node>

    <node pkg="mrtm" type="cobot_mrtm" name="mrtm" output="$(arg output)">
      <param name="config" value="$(arg config)"/>
    </node>

    <node pkg="mrtm" type="tour_guide" name="tour_guide" output="$(arg output)"
          if="$(arg guide)">
      <param name="config" value="$(arg config)"/>
      <param name="content" value="$(arg content)"/>
      <rosparam param="topics" subst_value="true">$(arg topics)</rosparam>
      <param name="strategy" value="$(arg strategy)" if="$(eval arg('strategy') != '')"/>
      <param name="start_place" value="$(arg start_place)"/>
      <param name="group" value="$(arg group)" if="$(eval arg('group') != '')"/>
      <param name="answers" value="$(arg answers)" if="$(eval arg('answers') != '')"/>
      <remap from="move_base" to="$(arg move_base)"/>
      <remap from="pose" to="$(arg pose)"/>
    </node>

    <!-- absolute names: the recorder files a relative name as written -->
    <node pkg="rosbag" type="record" name="record" output="log" if="$(eval arg('bag') != '')"
          args="--output-name=$(arg bag) --quiet /tf /tf_static /diagnostics
                $(arg pose_topic) /$(arg robot)/odom /$(arg robot)/behaviours/state
                /$(arg robot)/behaviours/pose /$(arg robot)/mrtm/diagnostics
                /$(arg robot)/tour_guide/path /$(arg robot)/tour_guide/markers
                /$(arg robot)/building_markers"/>
  </group>

  <include file="$(dirname)/rviz.launch" if="$(arg rviz)">
    <arg name="robot" value="$(arg robot)"/>
  </include>
</launch>
