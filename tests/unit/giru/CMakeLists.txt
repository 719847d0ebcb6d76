fw_test(unit_giru LABEL unit
        SOURCES test_giru_kinematics.cpp test_giru_dynamics.cpp test_giru_cube.cpp test_giru_ctc.cpp
        LIBS fw_giru eigen)
