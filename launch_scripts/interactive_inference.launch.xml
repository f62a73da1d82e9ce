<!-- ROS 2 launch file: the maze world and two active-inference agents from one experiment config.
     ros2 launch launch_scripts/interactive_inference.launch.xml config:=$PWD/config/sim2_leader_red.yaml
     Build first (launch_scripts/setup.sh); for rclpy tools also colcon-build interactive_inference_msgs.
     Not verifiable in this repository's CI (no ROS 2 there): launch_scripts/run_distributed.sh starts
     the same processes without ROS and is what the tests exercise.
     Recording: record:=true bag:=DIR starts the recorder too, and makes the others wait for it. -->
<launch>
  <arg name="config" default="$(dirname)/../config/sim2_leader_red.yaml"/>
  <arg name="bin_dir" default="$(dirname)/../target/release"/>
  <arg name="out" default="out/ros_run"/>
  <arg name="step_period" default="0.0"/>
  <arg name="step_timeout" default="10.0"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="out/ros_run_bag"/>
  <let name="observers" value="1" if="$(var record)"/>
  <let name="observers" value="0" unless="$(var record)"/>
  <executable name="maze_world" output="screen"
      cmd="$(var bin_dir)/world_node --ros-args --params-file $(var config) -p out:=$(var out) -p step_period:=$(var step_period) -p step_timeout:=$(var step_timeout) -p observers:=$(var observers)"/>
  <executable name="white_agent" output="screen"
      cmd="$(var bin_dir)/agent_node --ros-args --params-file $(var config) -p seat:=white -p observers:=$(var observers) -r __node:=white_agent"/>
  <executable name="grey_agent" output="screen"
      cmd="$(var bin_dir)/agent_node --ros-args --params-file $(var config) -p seat:=grey -p observers:=$(var observers) -r __node:=grey_agent"/>
  <executable name="recorder" output="screen" if="$(var record)"
      cmd="$(var bin_dir)/recorder_node --ros-args --params-file $(var config) -p out:=$(var bag)"/>
</launch>
