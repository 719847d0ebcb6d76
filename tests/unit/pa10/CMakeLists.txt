fw_test(unit_pa10 LABEL unit
        SOURCES test_kinematics.cpp test_ik.cpp test_potential.cpp test_constraints.cpp test_controller.cpp
        LIBS fw_pa10)
