fw_test(unit_erm_master LABEL unit
        SOURCES test_host_protocol.cpp test_erm_master.cpp test_erm_emulated_nodes.cpp
        LIBS fw_erm_master fw_canopen sim_erm_system sim_erm sim_can sim_hal)
target_compile_definitions(unit_erm_master PRIVATE CANOPEN_EDS_DIR="${PROJECT_SOURCE_DIR}/firmware/canopen/eds")
if(NOT FW_SANITIZE)
  # Heap guard (malloc interposed; not with the sanitizers).
  fw_test(unit_erm_master_no_heap LABEL unit
          SOURCES test_erm_master_no_heap.cpp $<TARGET_OBJECTS:alloc_counter>
          LIBS fw_erm_master fw_canopen sim_erm_system sim_erm sim_can sim_hal)
endif()
