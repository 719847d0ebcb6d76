# Scenario file parsing is a library so the sim tests load the very same files.
add_library(pa10_scenario_json STATIC scenario_json.cpp)
target_include_directories(pa10_scenario_json PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pa10_scenario_json PUBLIC sim_pa10 nlohmann_json::nlohmann_json)
target_compile_options(pa10_scenario_json PRIVATE -Wall -Wextra -Werror)

add_executable(pa10_sim pa10_sim.cpp)
target_link_libraries(pa10_sim PRIVATE pa10_scenario_json)
target_compile_options(pa10_sim PRIVATE -Wall -Wextra -Werror)
