fw_test(unit_pa10 LABEL unit
        SOURCES test_kinematics.cpp test_ik.cpp test_potential.cpp test_constraints.cpp test_controller.cpp
        LIBS fw_pa10)
if(NOT FW_SANITIZE)
  # The heap guard of tests/unit/alloc, applied to the PA10 control period.
  fw_test(unit_pa10_alloc LABEL unit SOURCES test_no_heap.cpp $<TARGET_OBJECTS:alloc_counter> LIBS fw_pa10)
endif()
