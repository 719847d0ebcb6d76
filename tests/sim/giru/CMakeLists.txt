fw_test(sim_giru LABEL sim SOURCES test_giru_scenarios.cpp test_giru_walls.cpp LIBS sim_giru_scenario)
target_compile_definitions(sim_giru PRIVATE GIRU_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_board/scenarios")

# The executable's contract: a bad scenario file is exit status 2 with the JSON path named.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/giru_bad_scenario.json
     "{\"cube\": {\"min_m\": [0.08, 0.1], \"max_m\": [0.15, 0.25, 0.5]}, \"operator\": {\"waypoints\": [[0, 0.1, 0.14, 0]]}}\n")
add_test(NAME sim_giru_bad_scenario_exit2
         COMMAND sh -c "$<TARGET_FILE:giru_sim> --scenario ${CMAKE_CURRENT_BINARY_DIR}/giru_bad_scenario.json --summary 2>err.txt; rc=$?; cat err.txt; grep -q 'cube.min_m' err.txt && test $rc -eq 2")
set_tests_properties(sim_giru_bad_scenario_exit2 PROPERTIES LABELS sim)
fw_test_needs(sim_giru_bad_scenario_exit2 giru_sim)
add_test(NAME sim_giru_summary_test2
         COMMAND sh -c "$<TARGET_FILE:giru_sim> --scenario ${PROJECT_SOURCE_DIR}/sim_board/scenarios/giru_test2.json --summary | grep -q max_cartesian_error_constrained_m")
set_tests_properties(sim_giru_summary_test2 PROPERTIES LABELS sim)
fw_test_needs(sim_giru_summary_test2 giru_sim)

# kin giru: the command-line contract other checks rely on.
add_test(NAME sim_giru_kin_unreachable_exit3
         COMMAND sh -c "$<TARGET_FILE:kin> giru ik 0.3 0.3 0; test $? -eq 3")
add_test(NAME sim_giru_kin_fk_ik
         COMMAND sh -c "$<TARGET_FILE:kin> giru fk 0.5 0.1 1.8 0.3 | grep -q '\"rotation\"' && $<TARGET_FILE:kin> giru ik 0.115 0.175 0 | grep -q '1.83234571942'")
set_tests_properties(sim_giru_kin_unreachable_exit3 sim_giru_kin_fk_ik PROPERTIES LABELS sim)
fw_test_needs(sim_giru_kin_unreachable_exit3 kin)
fw_test_needs(sim_giru_kin_fk_ik kin)

# tools/plot_giru.py on a test-2 log.  Debian's python3 (with python3-matplotlib from
# tools/deps), not whatever python3 is first on PATH; a missing matplotlib fails the test.
add_test(NAME sim_giru_plots
         COMMAND sh -c "$<TARGET_FILE:giru_sim> --scenario ${PROJECT_SOURCE_DIR}/sim_board/scenarios/giru_test2.json --log giru_test2.csv && /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/plot_giru.py giru_plots giru_test2.csv --scenario ${PROJECT_SOURCE_DIR}/sim_board/scenarios/giru_test2.json && test -s giru_plots/giru_test2_fig12_error.png")
set_tests_properties(sim_giru_plots PROPERTIES LABELS sim)
fw_test_needs(sim_giru_plots giru_sim)
