# Every executable of the virtual board with bad command lines and bad scenario files: each case
# must exit 2 with a message on stderr within its time limit (no crash, hang or sanitizer
# report; in the host-asan build too).  Needs no CAN bus.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME cli_bad_input
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.py $<TARGET_FILE_DIR:erm_sim>
                 ${PROJECT_SOURCE_DIR}/sim_board/scenarios)
set_tests_properties(cli_bad_input PROPERTIES LABELS "unit;faults" TIMEOUT 900)
fw_test_needs(cli_bad_input erm_sim pa10_sim giru_sim pa10_campaign drive_node wrist_node erm_master erm_robot kin ermctl)
# ermctl joystick --device through its command line: recorded streams and a FIFO, --dry-run.
add_test(NAME cli_joystick_replay
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/joystick_replay.py $<TARGET_FILE:ermctl>)
set_tests_properties(cli_joystick_replay PROPERTIES LABELS unit TIMEOUT 120)
fw_test_needs(cli_joystick_replay ermctl)
