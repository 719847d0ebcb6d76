add_executable(giru_sim giru_sim_main.cpp)
target_link_libraries(giru_sim PRIVATE sim_giru_scenario sim_cli)
target_include_directories(giru_sim PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(giru_sim PRIVATE -Wall -Wextra -Werror)
