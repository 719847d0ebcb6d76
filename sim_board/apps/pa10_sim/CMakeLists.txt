# Scenario file parsing is a library so the sim tests load the very same files.
add_library(pa10_scenario_json STATIC scenario_json.cpp)
target_include_directories(pa10_scenario_json PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pa10_scenario_json PUBLIC sim_pa10 sim_scenario_reader nlohmann_json::nlohmann_json)
target_compile_options(pa10_scenario_json PRIVATE -Wall -Wextra -Werror)

add_executable(pa10_sim pa10_sim.cpp)
target_link_libraries(pa10_sim PRIVATE pa10_scenario_json sim_cli)
target_compile_options(pa10_sim PRIVATE -Wall -Wextra -Werror)

# The experiment sweep (start poses x directions): the table behind tools/campaign pa10.
add_executable(pa10_campaign ${CMAKE_CURRENT_SOURCE_DIR}/../pa10_campaign/pa10_campaign.cpp)
target_link_libraries(pa10_campaign PRIVATE sim_pa10 sim_cli)
target_compile_options(pa10_campaign PRIVATE -Wall -Wextra -Werror)
