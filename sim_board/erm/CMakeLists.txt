# sim_erm: the ERM robot and patient plant.  Plain C++ (no OS), so it builds for the target too.
add_library(sim_erm STATIC erm_plant.cpp)
target_include_directories(sim_erm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sim_erm PUBLIC sim_hal sim_plant)
target_compile_options(sim_erm PRIVATE ${FW_WARNINGS})
