# The joint-loop step experiment, shared by the host sim test, the demo and the
# processor-in-the-loop image so all three run literally the same code.
add_library(sim_joint_demo STATIC joint_step_demo.cpp)
target_include_directories(sim_joint_demo PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sim_joint_demo PUBLIC fw_joint sim_hal)
target_compile_options(sim_joint_demo PRIVATE -Wall -Wextra -Werror)
