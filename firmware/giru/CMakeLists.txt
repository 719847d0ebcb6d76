# GIRU 4-DOF haptic interface: geometric and dynamic models, virtual cube, computed torque.
fw_library(fw_giru SOURCES giru_cube.cpp giru_ctc.cpp giru_models.cpp DEPS fw_core eigen)
fw_header_check(fw_giru giru_params.hpp giru_kinematics.hpp giru_dynamics.hpp giru_cube.hpp giru_ctc.hpp)
