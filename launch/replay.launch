<launch>
  <!-- Plays a bag (simulated or recorded from the instruments) with its clock into rviz (docs/rig.md). -->
  <arg name="bag" doc="bag file to play"/>
  <arg name="rate" default="1" doc="playback speed factor"/>
  <arg name="rviz" default="true" doc="open rviz with config/tribo_rig.rviz"/>
  <param name="/use_sim_time" value="true"/>
  <node name="player" pkg="rosbag" type="play" required="true" output="screen"
        args="--clock --rate $(arg rate) $(arg bag)"/>
  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(find tribo_rig)/config/tribo_rig.rviz"/>
</launch>
