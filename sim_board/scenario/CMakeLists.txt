# sim_scenario_reader: the one strict reader of the ERM, PA10 and GIRU scenario files (host only).
find_package(nlohmann_json 3 REQUIRED)
add_library(sim_scenario_reader STATIC scenario_reader.cpp)
target_include_directories(sim_scenario_reader PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sim_scenario_reader PUBLIC nlohmann_json::nlohmann_json)
target_compile_options(sim_scenario_reader PRIVATE -Wall -Wextra -Werror -Wconversion -Wshadow)
