# The layering rule (README "Layout"): firmware/ and hal/ include nothing outside firmware/
# and hal/.  The checker first proves itself on a tree with known offences.
add_test(NAME unit_include_layering
         COMMAND sh -c "/usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.py --self-test && /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.py ${PROJECT_SOURCE_DIR}")
set_tests_properties(unit_include_layering PROPERTIES LABELS unit TIMEOUT 60)
fw_test_needs(unit_include_layering)
