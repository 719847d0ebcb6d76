fw_test(sim_pa10_scenarios LABEL sim SOURCES test_pa10_sim.cpp LIBS pa10_scenario_json)
target_compile_definitions(sim_pa10_scenarios PRIVATE PA10_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_board/scenarios")
# A malformed scenario file: exit status 2 and the JSON path of the problem on stderr.
add_test(NAME sim_pa10_bad_scenario
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:pa10_sim> -DFILE=${CMAKE_CURRENT_SOURCE_DIR}/bad_scenario.json
                 -DEXPECT=$.q0[3] -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit2.cmake)
set_tests_properties(sim_pa10_bad_scenario PROPERTIES LABELS sim)
