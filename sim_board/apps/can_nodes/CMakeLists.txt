# CAN node executables of the virtual board (host only): each a node application on a
# SocketCAN interface with a simulated plant, paced in real time (or free-running).
#   drive_node --bus IFACE --node N      CiA 402 joint drive (needs firmware/canopen's DriveNode)
#   wrist_node --bus IFACE [--node 5]    passive-wrist encoder node (theta4, theta5 at each SYNC)
if(NOT TARGET fw_canopen)
  message(STATUS "can_nodes: fw_canopen not there yet; node executables skipped")
  return()
endif()

add_library(can_nodes_lib STATIC node_runtime.cpp)
target_include_directories(can_nodes_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(can_nodes_lib PUBLIC fw_canopen sim_can hal)
target_compile_options(can_nodes_lib PRIVATE ${FW_WARNINGS})

add_executable(wrist_node wrist_node_main.cpp)
target_link_libraries(wrist_node PRIVATE can_nodes_lib)
target_compile_options(wrist_node PRIVATE -Wall -Wextra -Werror)

if(EXISTS ${PROJECT_SOURCE_DIR}/firmware/canopen/drive_node.cpp)
  add_executable(drive_node drive_node_main.cpp)
  target_link_libraries(drive_node PRIVATE can_nodes_lib fw_canopen fw_joint sim_hal)
  target_compile_options(drive_node PRIVATE -Wall -Wextra -Werror)
endif()
