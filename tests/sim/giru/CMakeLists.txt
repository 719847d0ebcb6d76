fw_test(sim_giru LABEL sim SOURCES test_giru_scenarios.cpp LIBS sim_giru_scenario)
target_compile_definitions(sim_giru PRIVATE GIRU_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_board/scenarios")

# The executable's contract: a bad scenario file is exit status 2 with the JSON path named.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/giru_bad_scenario.json
     "{\"cube\": {\"min_m\": [0.08, 0.1], \"max_m\": [0.15, 0.25, 0.5]}, \"operator\": {\"waypoints\": [[0, 0.1, 0.14, 0]]}}\n")
add_test(NAME sim_giru_bad_scenario_exit2
         COMMAND sh -c "$<TARGET_FILE:giru_sim> --scenario ${CMAKE_CURRENT_BINARY_DIR}/giru_bad_scenario.json --summary 2>err.txt; rc=$?; cat err.txt; grep -q '/cube/min_m' err.txt && test $rc -eq 2")
set_tests_properties(sim_giru_bad_scenario_exit2 PROPERTIES LABELS sim)
add_test(NAME sim_giru_summary_test2
         COMMAND sh -c "$<TARGET_FILE:giru_sim> --scenario ${PROJECT_SOURCE_DIR}/sim_board/scenarios/giru_test2.json --summary | grep -q max_cartesian_error_constrained_m")
set_tests_properties(sim_giru_summary_test2 PROPERTIES LABELS sim)
