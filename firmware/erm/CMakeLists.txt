# ERM laparoscopic camera assistant: Cartesian controller (kinematics, planner, dead-beat PI,
# fulcrum estimate, manipulability, error analysis, command interpreter).
fw_library(fw_erm SOURCES erm_fulcrum.cpp erm_commands.cpp erm_controller.cpp DEPS fw_core)
fw_header_check(fw_erm erm_robot.hpp erm_kinematics.hpp erm_analysis.hpp erm_manipulability.hpp
                erm_pi.hpp erm_fulcrum.hpp erm_commands.hpp erm_controller.hpp erm_refusal.hpp)
