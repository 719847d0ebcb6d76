fw_test(sim_erm_plant LABEL sim SOURCES test_erm_plant.cpp test_erm_joint_servo.cpp LIBS sim_erm fw_erm fw_joint)
