fw_test(unit_core LABEL unit SOURCES test_static_vector.cpp test_ring_buffer.cpp test_fault.cpp test_scheduler.cpp
        LIBS fw_core sim_hal)
