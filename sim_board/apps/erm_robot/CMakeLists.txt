# erm_robot: the ERM drives, wrist node and plant as one process on SocketCAN, stepped one SYNC
# period per SYNC (erm_sim --bus IFACE forks it).
add_executable(erm_robot erm_robot_main.cpp)
target_link_libraries(erm_robot PRIVATE erm_sim_lib node_runtime)
target_compile_options(erm_robot PRIVATE -Wall -Wextra -Werror)
