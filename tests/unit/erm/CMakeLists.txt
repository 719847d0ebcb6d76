fw_test(unit_erm LABEL unit
        SOURCES test_kinematics.cpp test_analysis.cpp test_manipulability.cpp test_pi.cpp test_rls.cpp
                test_commands.cpp test_controller.cpp
        LIBS fw_erm fw_core eigen)

# Heap guard (DESIGN.md section 4): the controller's periods never allocate.  The counter
# interposes malloc, so it is absent from the sanitizer build.
if(TARGET alloc_counter)
  fw_test(unit_erm_no_heap LABEL unit SOURCES test_erm_no_heap.cpp $<TARGET_OBJECTS:alloc_counter>
          LIBS fw_erm fw_core)
endif()
