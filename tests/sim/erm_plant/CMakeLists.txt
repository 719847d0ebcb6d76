fw_test(sim_erm_plant LABEL sim SOURCES test_erm_plant.cpp LIBS sim_erm fw_erm)
