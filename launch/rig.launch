<launch>
  <!-- The virtual rig (docs/rig.md): simulator + shaker + electrometer in sim time; optionally rosbag record of
       the rig topics and rviz. The simulator is required: the launch ends when its run of `duration` does. -->
  <arg name="bed_mass" default="0.001" doc="kg, bed mass (1 g = 95 beads of 2 mm glass), at most 1 kg"/>
  <arg name="duration" default="20" doc="s of sim time vibrated after settling"/>
  <arg name="seed" default="1" doc="seed of the bed's placement"/>
  <arg name="pace" default="0" doc="real-time factor cap; 0 = as fast as possible"/>
  <arg name="record" default="false" doc="rosbag record the rig topics to `bag`"/>
  <arg name="bag" default="$(optenv PWD /tmp)/rig.bag" doc="bag file written when record is true"/>
  <arg name="rviz" default="false" doc="open rviz with config/tribo_rig.rviz"/>
  <arg name="rviz_respawn" default="false" doc="start rviz again when it exits (rviz.test kills one that hangs at its OpenGL start)"/>
  <arg name="snapshots" default="false" doc="run the snapshot node (service snapshot/render)"/>
  <arg name="snapshot_every" default="0" doc="s of sim time between PNG snapshots; 0 = on request only"/>
  <arg name="snapshot_dir" default="$(optenv PWD /tmp)/snapshots" doc="where the snapshot node writes"/>
  <arg name="pour_at" default="0" doc="s of sim time: stop the shaker then and pour into the Faraday cup (the lab protocol's t_v); 0 = no pour"/>
  <arg name="pours" default="1" doc="electrometer/measure readings taken after a pour_at stop"/>
  <arg name="pour_settle" default="0.5" doc="s of sim time between the pour_at stop and the first pour (the bed comes to rest)"/>
  <arg name="wait_for" default="" doc="more topics (space-separated) the simulator waits for a subscriber of before its first step: a test's own subscriptions, so that it misses nothing"/>
  <arg name="required" default="true" doc="end the launch when the simulator's run ends (tests: false)"/>
  <arg name="rig_file" default="$(find tribo_rig)/config/rig.yaml"/>
  <arg name="charging_file" default="$(find tribo_rig)/config/charging.yaml"/>

  <param name="/use_sim_time" value="true"/>
  <rosparam command="load" file="$(arg rig_file)" ns="rig"/>
  <rosparam command="load" file="$(arg charging_file)" ns="charging"/>
  <param name="rig_file" value="$(arg rig_file)"/>
  <param name="charging_file" value="$(arg charging_file)"/>

  <node name="simulator" pkg="tribo_rig" type="simulator" required="$(arg required)" output="screen">
    <param name="bed_mass" value="$(arg bed_mass)"/>
    <param name="duration" value="$(arg duration)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="pace" value="$(arg pace)"/>
    <!-- start only when the shaker, the electrometer and (when recording) rosbag are listening; a topic
         named twice needs two subscribers -->
    <param name="wait_for_shaker" value="true"/>
    <param name="wait_for_subscribers"
           value="$(eval 'bed/charge' + (' bed/charge particles/states collisions/stats /clock' if arg('record') else '') + (' particles/states' if arg('snapshots') else '') + (' bed/charge' if float(arg('pour_at')) > 0 else '') + ' ' + arg('wait_for'))"/>
  </node>
  <node name="shaker" pkg="tribo_rig" type="shaker" output="screen"/>
  <!-- the electrometer divides by the bed mass that comes with bed/charge (~bed_mass: a weighed bed) -->
  <!-- with pour_at, it reads only the pours (as the lab's Faraday cup): no stream at electrometer.rate -->
  <node name="electrometer" pkg="tribo_rig" type="electrometer" output="screen">
    <param name="stream" value="$(eval float(arg('pour_at')) == 0)"/>
  </node>

  <!-- the lab protocol: at pour_at, shaker/stop, then electrometer/measure (each reading published, so recorded) -->
  <node if="$(eval float(arg('pour_at')) > 0)" name="pour" pkg="tribo_rig" type="pour" output="screen">
    <param name="at" value="$(arg pour_at)"/>
    <param name="pours" value="$(arg pours)"/>
    <param name="settle" value="$(arg pour_settle)"/>
  </node>

  <node if="$(arg snapshots)" name="snapshot" pkg="tribo_rig" type="snapshot" output="screen">
    <param name="every" value="$(arg snapshot_every)"/>
    <param name="directory" value="$(arg snapshot_dir)"/>
  </node>

  <node if="$(arg record)" name="recorder" pkg="rosbag" type="record" output="screen"
        args="-O $(arg bag) /clock /tf particles/states particles/cloud bed/charge collisions/stats rig/markers
              shaker/drive shaker/state electrometer/reading /diagnostics"/>
  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" respawn="$(arg rviz_respawn)"
        args="-d $(find tribo_rig)/config/tribo_rig.rviz"/>
</launch>
