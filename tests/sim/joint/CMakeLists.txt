fw_test(sim_joint LABEL sim SOURCES test_joint_step.cpp LIBS sim_joint_demo sim_host_clock)
