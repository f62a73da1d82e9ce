# ROS 2 interface package for the messages in msg/ (the Rust crate builds with cargo, not this).
cmake_minimum_required(VERSION 3.8)
project(interactive_inference_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/MazeLayout.msg"
  "msg/WorldState.msg"
  "msg/AgentAction.msg"
  "msg/AgentDiagnostics.msg"
  "msg/TrialOutcome.msg"
  DEPENDENCIES builtin_interfaces
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
