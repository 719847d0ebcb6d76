# HIL tests: real processes speaking CAN over a real SocketCAN interface (vcan0).  Each test
# executable is registered through tools/vcan-run, which runs it directly where the host
# kernel has vcan and inside User-Mode Linux where it has none (this machine).
#   ctest -L hil            (from any build directory of the host preset)
find_package(Threads REQUIRED)
set(HIL_RUNNER ${PROJECT_SOURCE_DIR}/tools/vcan-run)

# What every HIL test links (the vcan helpers and the test runner's main), compiled once.
add_library(hil_support OBJECT hil_support.cpp)
target_link_libraries(hil_support PUBLIC cpputest sim_can)
target_include_directories(hil_support PUBLIC ${PROJECT_SOURCE_DIR})
# Where the node executables are: the same bin/ as the tests (hil::BinPath).
target_compile_definitions(hil_support PRIVATE HIL_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

# hil_test(NAME SOURCES ... [LIBS ...] [DEPENDS executables...])
function(hil_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;DEPENDS" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:hil_support> $<TARGET_OBJECTS:test_main>)
  target_link_libraries(${name} PRIVATE cpputest sim_can Threads::Threads ${T_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  if(T_DEPENDS)
    add_dependencies(${name} ${T_DEPENDS})
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  # vcan-run's own timeout is a little shorter than ctest's, so a hung guest is reported
  # as a timeout with its console rather than killed silently.
  math(EXPR uml_timeout "${T_TIMEOUT} - 20")
  add_test(NAME ${name}
           COMMAND ${HIL_RUNNER} -q --timeout ${uml_timeout} $<TARGET_FILE:${name}> -c -v)
  set_tests_properties(${name} PROPERTIES LABELS hil TIMEOUT ${T_TIMEOUT}
                       # Real-time processes over vcan inside User-Mode Linux: alone on the
                       # machine, so a busy neighbour (a sim, the voice corpus) cannot make a
                       # deadline test flake (hil_cia402_master did, next to an ASan build).
                       RUN_SERIAL TRUE)
  fw_test_needs(${name} ${name} ${T_DEPENDS})
endfunction()

hil_test(hil_can_transport SOURCES test_transport.cpp)
hil_test(hil_drive_node SOURCES test_drive_node.cpp DEPENDS drive_node)
# The drive's watchdog EMCY latency and SDO round trip from kernel time stamps (tools/bench
# reads its figures through FW_BENCH_JSON); a generic CiA 402 master against drive_node.
hil_test(hil_drive_watchdog SOURCES test_drive_watchdog.cpp DEPENDS drive_node TIMEOUT 600)
# 50 trials per way of losing the master in the gate (tools/bench runs 100 for its figures).
# Exit 77: the host starved the guest and too few clean trials could be measured (skipped).
set_tests_properties(hil_drive_watchdog PROPERTIES ENVIRONMENT FW_WATCHDOG_TRIALS=50 SKIP_RETURN_CODE 77)
hil_test(hil_cia402_master SOURCES test_cia402_master.cpp DEPENDS drive_node)
# Wireshark's CANopen dissector (tshark, Debian package tshark, installed by tools/deps) reads
# a capture of the nodes.
find_program(TSHARK tshark REQUIRED)
hil_test(hil_canopen_dissector SOURCES test_canopen_dissector.cpp DEPENDS drive_node wrist_node)
hil_test(hil_wrist_node SOURCES test_wrist_node.cpp DEPENDS wrist_node ermctl)
hil_test(hil_erm_bus SOURCES test_erm_bus.cpp DEPENDS drive_node wrist_node)
# The ERM with separate processes over vcan (erm_sim --bus forks erm_robot) against the
# in-process run of the same scenario.
find_package(nlohmann_json 3 REQUIRED)
hil_test(hil_erm_sim_bus SOURCES test_erm_sim_bus.cpp LIBS nlohmann_json::nlohmann_json
         DEPENDS erm_sim erm_robot TIMEOUT 600)
target_compile_definitions(hil_erm_sim_bus PRIVATE ERM_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_board/scenarios")
# A spoken command end to end: WAV -> ermvoice -> vcan -> erm_master (erm_sim --bus) -> plant.
hil_test(hil_voice_e2e SOURCES test_voice_e2e.cpp LIBS nlohmann_json::nlohmann_json fw_erm_master
         DEPENDS ermvoice erm_sim erm_robot TIMEOUT 600)
target_compile_definitions(hil_voice_e2e PRIVATE VOICE_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios")
# ermctl joystick: a recorded stick stream (raw input_event records) -> ermctl --bus -> the
# frames on vcan0, byte for byte those the replay computes.
hil_test(hil_joystick_bus SOURCES test_joystick_bus.cpp LIBS ermctl_joystick fw_erm_master DEPENDS ermctl)
