# erm_sim: ERM scenario runner (in-process lockstep, or master and robot processes over SocketCAN).
add_library(erm_sim_lib STATIC erm_scenario.cpp)
target_include_directories(erm_sim_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(erm_sim_lib PUBLIC sim_erm_system sim_host_clock sim_scenario_reader nlohmann_json::nlohmann_json)
target_compile_options(erm_sim_lib PRIVATE -Wall -Wextra -Werror)

add_executable(erm_sim erm_sim_main.cpp erm_bus_mode.cpp)
target_link_libraries(erm_sim PRIVATE erm_sim_lib node_runtime sim_cli)
target_compile_options(erm_sim PRIVATE -Wall -Wextra -Werror)
