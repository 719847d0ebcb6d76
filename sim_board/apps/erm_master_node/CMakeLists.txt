# erm_master --bus IFACE [--node 1]: the ERM master node application on SocketCAN.
add_executable(erm_master erm_master_main.cpp)
target_link_libraries(erm_master PRIVATE fw_erm_master sim_erm_system node_runtime sim_can)
target_include_directories(erm_master PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(erm_master PRIVATE -Wall -Wextra -Werror)
