# sim_erm_system: the whole ERM (master, drives, wrist node, plant, host port) on one
# in-process CAN bus in lockstep, and the scenario metrics.  Plain C++ with fixed sizes, so the
# processor-in-the-loop image can run the same harness; on the host the wrist node comes from
# the CAN node executables' library, elsewhere its source is compiled in.
if(NOT EXISTS ${PROJECT_SOURCE_DIR}/firmware/apps/erm_master.hpp)
  return()
endif()
set(ERM_SYSTEM_SOURCES erm_system.cpp erm_metrics.cpp)
set(ERM_SYSTEM_DEPS fw_erm_master fw_canopen fw_erm sim_erm sim_can sim_hal)
if(FW_BOARD STREQUAL "host")
  list(APPEND ERM_SYSTEM_DEPS can_nodes_lib)
else()
  list(APPEND ERM_SYSTEM_SOURCES ${PROJECT_SOURCE_DIR}/sim_board/apps/can_nodes/wrist_encoder_node.cpp)
endif()
fw_library(sim_erm_system SOURCES ${ERM_SYSTEM_SOURCES} DEPS ${ERM_SYSTEM_DEPS})
fw_header_check(sim_erm_system erm_system.hpp erm_metrics.hpp)
