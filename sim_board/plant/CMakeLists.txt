add_library(sim_plant STATIC dc_motor.cpp)
target_include_directories(sim_plant PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(sim_plant PRIVATE -Wall -Wextra -Werror)
