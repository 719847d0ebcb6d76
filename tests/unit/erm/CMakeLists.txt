fw_test(unit_erm LABEL unit
        SOURCES test_kinematics.cpp test_analysis.cpp test_manipulability.cpp test_pi.cpp test_rls.cpp
                test_commands.cpp test_controller.cpp
        LIBS fw_erm fw_core eigen)
