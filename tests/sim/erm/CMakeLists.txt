# The whole ERM closed loop (master, drives, wrist node, plant) on the in-process bus: the
# paper's figures and the README's claims on the shipped scenarios, the scenario-file checks, and the heap guard.
set(ERM_SCENARIO_DIR ${PROJECT_SOURCE_DIR}/sim_board/scenarios)
fw_test(sim_erm_scenarios LABEL sim TIMEOUT 1200
        SOURCES test_erm_scenarios.cpp test_scenario_files.cpp test_erm_metrics.cpp
        LIBS erm_sim_lib)
target_compile_definitions(sim_erm_scenarios PRIVATE ERM_SCENARIO_DIR="${ERM_SCENARIO_DIR}")

# A living patient: one case per failure of the still-patient controller (breathing, knocks,
# unasked depth, "in" with a long estimate, first estimates 90 mm off).
fw_test(sim_erm_living_patient LABEL sim TIMEOUT 1200 SOURCES test_erm_living_patient.cpp LIBS erm_sim_lib)

# erm_sim itself: bad scenario files exit with status 2 and name the JSON path.
add_test(NAME sim_erm_sim_bad_files
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/erm_sim_bad_files.py $<TARGET_FILE:erm_sim>)
set_tests_properties(sim_erm_sim_bad_files PROPERTIES LABELS sim TIMEOUT 120)
fw_test_needs(sim_erm_sim_bad_files erm_sim)

# No heap during a scenario: the allocation counter interposes malloc (not under ASan).
if(NOT FW_SANITIZE)
  fw_test(sim_erm_no_heap LABEL sim TIMEOUT 600
          SOURCES test_erm_system_no_heap.cpp $<TARGET_OBJECTS:alloc_counter>
          LIBS sim_erm_system)
endif()

# The normal-surgery campaign (tools/campaign): a reduced set, judged on the criteria a
# patient's safety rests on; `tools/campaign` runs the full 200 cases on every criterion.
add_test(NAME campaign_erm_safety
         COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/campaign --cases 32 --seed 7 -j 2 --criteria safety)
set_tests_properties(campaign_erm_safety PROPERTIES LABELS campaign TIMEOUT 900
                     ENVIRONMENT "ERM_SIM=$<TARGET_FILE:erm_sim>")
fw_test_needs(campaign_erm_safety erm_sim)
