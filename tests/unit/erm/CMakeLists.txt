fw_test(unit_erm LABEL unit
        SOURCES test_kinematics.cpp test_analysis.cpp test_manipulability.cpp test_pi.cpp test_fulcrum.cpp
                test_commands.cpp test_controller.cpp
        LIBS fw_erm fw_core eigen)

# Heap guard (DESIGN.md section 4): the controller's periods never allocate.  The counter
# interposes malloc, so it is absent from the sanitizer build.
if(NOT FW_SANITIZE)
  fw_test(unit_erm_no_heap LABEL unit SOURCES test_erm_no_heap.cpp $<TARGET_OBJECTS:alloc_counter>
          LIBS fw_erm fw_core)
endif()

# The `kin erm` command-line interface (its verbs and exit statuses).
add_test(NAME kin_erm_cli COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/kin_erm_cli_test.py $<TARGET_FILE:kin>)
set_tests_properties(kin_erm_cli PROPERTIES LABELS unit TIMEOUT 60)
fw_test_needs(kin_erm_cli kin)
