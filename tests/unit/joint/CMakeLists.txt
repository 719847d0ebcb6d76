fw_test(unit_joint LABEL unit
        SOURCES test_encoder_position.cpp test_pid.cpp test_interpolator.cpp test_joint_controller.cpp
        LIBS fw_joint sim_hal sim_joint_demo)
