set(UNIT_CAN_SOURCES test_can_bits.cpp test_in_process_bus.cpp test_can_error_frame.cpp test_scripted_port.cpp)
set(UNIT_CAN_LIBS sim_can)
# The node applications (firmware/canopen: drive and wrist encoder node) on the bus.
if(TARGET fw_canopen)
  list(APPEND UNIT_CAN_SOURCES test_nodes_on_bus.cpp)
  list(APPEND UNIT_CAN_LIBS fw_canopen sim_hal)
endif()
fw_test(unit_can LABEL unit SOURCES ${UNIT_CAN_SOURCES} LIBS ${UNIT_CAN_LIBS})
