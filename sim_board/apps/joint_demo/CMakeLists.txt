add_executable(joint_demo joint_demo_main.cpp)
target_link_libraries(joint_demo PRIVATE sim_joint_demo sim_host_clock)
target_include_directories(joint_demo PRIVATE ${PROJECT_SOURCE_DIR})
