fw_test(unit_joint LABEL unit SOURCES test_encoder_position.cpp LIBS fw_joint sim_hal)
