# The transports, the bit counting, and the node applications (firmware/canopen: drive and
# wrist encoder node) on the bus.
fw_test(unit_can LABEL unit
        SOURCES test_can_bits.cpp test_in_process_bus.cpp test_can_error_frame.cpp test_scripted_port.cpp
                test_nodes_on_bus.cpp test_erm_frame_json.cpp
        LIBS sim_can fw_canopen sim_hal sim_can_json)
