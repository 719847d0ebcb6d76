# CAN node executables of the virtual board (host only): each a firmware node application on a
# SocketCAN interface with a simulated plant, paced in real time (or free-running) by node_runtime.
#   drive_node --bus IFACE --node N      CiA 402 joint drive (canopen::DriveNode)
#   wrist_node --bus IFACE [--node 5]    passive-wrist encoder node (canopen::WristEncoderNode)
add_executable(wrist_node wrist_node_main.cpp)
target_link_libraries(wrist_node PRIVATE node_runtime fw_canopen)
target_compile_options(wrist_node PRIVATE -Wall -Wextra -Werror)

add_executable(drive_node drive_node_main.cpp)
target_link_libraries(drive_node PRIVATE node_runtime fw_canopen fw_joint sim_hal)
target_compile_options(drive_node PRIVATE -Wall -Wextra -Werror)
