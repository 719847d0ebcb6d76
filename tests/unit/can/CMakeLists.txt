fw_test(unit_can LABEL unit SOURCES test_can_bits.cpp test_in_process_bus.cpp test_can_error_frame.cpp
        LIBS sim_can)
