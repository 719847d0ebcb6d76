# GIRU on the virtual board: the arm plant (plain C++, also usable on the target images) and,
# on the host, the JSON scenario runner behind giru_sim and the sim tests.
add_library(sim_giru_plant STATIC giru_plant.cpp)
target_include_directories(sim_giru_plant PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sim_giru_plant PUBLIC fw_giru)
target_compile_options(sim_giru_plant PRIVATE -Wall -Wextra -Werror)

if(FW_BOARD STREQUAL "host")
  find_package(nlohmann_json 3 REQUIRED)
  add_library(sim_giru_scenario STATIC giru_scenario.cpp)
  target_include_directories(sim_giru_scenario PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(sim_giru_scenario PUBLIC sim_giru_plant fw_core PRIVATE sim_scenario_reader nlohmann_json::nlohmann_json)
  target_compile_options(sim_giru_scenario PRIVATE -Wall -Wextra -Werror)
endif()
