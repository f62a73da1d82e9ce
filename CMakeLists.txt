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

# `ros2 run interactive_inference_msgs world_node|agent_node|recorder_node|participant_node|live_view_node`:
# install the cargo-built nodes
# (build them first with `cargo build --release`; skipped when they are not there).
install(PROGRAMS
  ${CMAKE_CURRENT_SOURCE_DIR}/target/release/world_node
  ${CMAKE_CURRENT_SOURCE_DIR}/target/release/agent_node
  ${CMAKE_CURRENT_SOURCE_DIR}/target/release/recorder_node
  ${CMAKE_CURRENT_SOURCE_DIR}/target/release/participant_node
  ${CMAKE_CURRENT_SOURCE_DIR}/target/release/live_view_node
  DESTINATION lib/${PROJECT_NAME}
  OPTIONAL)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
