fw_library(fw_joint SOURCES encoder_position.cpp pid.cpp setpoint_interpolator.cpp joint_controller.cpp joint_loop.cpp
           DEPS fw_core hal)
fw_header_check(fw_joint encoder_position.hpp pid.hpp setpoint_interpolator.hpp joint_controller.hpp joint_loop.hpp)
