# PA10-7C cooperative platform: kinematics, adaptive-DLS IK with null-space singularity
# avoidance, admittance control, virtual constraints, planner (paper: pa10-singularity-management).
fw_library(fw_pa10 SOURCES constraints.cpp controller.cpp instantiations.cpp DEPS fw_core eigen)
fw_header_check(fw_pa10 kinematics.hpp decomposition.hpp potential.hpp ik.hpp constraints.hpp controller.hpp)
