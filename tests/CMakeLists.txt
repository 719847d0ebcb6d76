# tests/: CppUTest executables registered with CTest.
# Labels: unit (one firmware module), sim (closed loop on the plant), hil (processes over
# vcan), target (images on the emulated Cortex-M4F).
find_path(CPPUTEST_INCLUDE_DIR CppUTest/TestHarness.h REQUIRED)
find_library(CPPUTEST_LIB CppUTest REQUIRED)
find_library(CPPUTEST_EXT_LIB CppUTestExt REQUIRED)
add_library(cpputest INTERFACE)
target_include_directories(cpputest SYSTEM INTERFACE ${CPPUTEST_INCLUDE_DIR})
target_link_libraries(cpputest INTERFACE ${CPPUTEST_LIB} ${CPPUTEST_EXT_LIB})
# CppUTest's new/malloc macros would rewrite Eigen's and our placement new; leak checking is
# done by ASan in the host-asan build instead, and heap use by tests/unit/alloc.
target_compile_definitions(cpputest INTERFACE CPPUTEST_MEM_LEAK_DETECTION_DISABLED)

add_library(test_main OBJECT support/test_main.cpp)
target_link_libraries(test_main PUBLIC cpputest)

# fw_test_needs(TEST [TARGETS...]): the build targets test TEST runs (its executable, the
# executables its script starts).  Call it in the directory of add_test, after the test's
# LABELS are set: each label L gets a build target tests_L that builds what L's tests need,
# so a preset that runs only some labels builds only those (CMakePresets.json: host-asan,
# host-tsan).  Every test must be declared: a test without it is a configure error (see
# fw_check_test_needs below), so a label's build target cannot silently miss an executable.
function(fw_test_needs test)
  get_test_property(${test} LABELS labels)
  if(NOT labels)
    message(FATAL_ERROR "fw_test_needs(${test}): the test has no LABELS (set them first)")
  endif()
  set_property(GLOBAL APPEND PROPERTY FW_DECLARED_TESTS ${test})
  # ctest -j starts the tests of highest COST first.  A fresh build directory (CI) has no
  # measured costs, and the long tests (the whole-ERM sims, the campaign, the voice corpus,
  # the PIL run) are those given long timeouts: starting them first keeps both cores busy
  # to the end instead of leaving one long test alone at the tail.
  get_test_property(${test} TIMEOUT timeout)
  get_test_property(${test} COST cost)
  if(timeout AND NOT cost)
    set_tests_properties(${test} PROPERTIES COST ${timeout})
  endif()
  foreach(label ${labels})
    set_property(GLOBAL APPEND PROPERTY FW_TEST_LABELS ${label})
    set_property(GLOBAL APPEND PROPERTY FW_TESTS_NEED_${label} ${ARGN})
  endforeach()
endfunction()

# fw_test(NAME LABEL label[;label...] SOURCES ... LIBS ... [NEEDS executables...])
function(fw_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "LABEL;SOURCES;LIBS;NEEDS" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:test_main>)
  target_link_libraries(${name} PRIVATE cpputest ${T_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  if(FW_SANITIZE_THREAD)
    # GCC 12's ThreadSanitizer aborts on kernels that randomise mmap with more bits than it
    # expects (vm.mmap_rnd_bits 32 on some recent kernels); without address randomisation
    # it runs everywhere.  A report fails the test at once.
    add_test(NAME ${name} COMMAND setarch -R $<TARGET_FILE:${name}> -c -v)
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1")
  else()
    add_test(NAME ${name} COMMAND ${name} -c -v)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABEL}" TIMEOUT ${T_TIMEOUT})
  fw_test_needs(${name} ${name} ${T_NEEDS})
endfunction()

add_subdirectory(unit)
add_subdirectory(sim)
add_subdirectory(cli)
if(NOT FW_SANITIZE)
  add_subdirectory(target)
  add_subdirectory(hil)
endif()
add_subdirectory(voice)

# Every test declared its needs (fw_test_needs): walk the directories below tests/ and
# compare.  Then one build target per label.
function(fw_collect_tests dir out)
  get_property(tests DIRECTORY ${dir} PROPERTY TESTS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirs})
    fw_collect_tests(${sub} sub_tests)
    list(APPEND tests ${sub_tests})
  endforeach()
  set(${out} ${tests} PARENT_SCOPE)
endfunction()
fw_collect_tests(${CMAKE_CURRENT_SOURCE_DIR} all_tests)
get_property(declared GLOBAL PROPERTY FW_DECLARED_TESTS)
foreach(t ${all_tests})
  if(NOT t IN_LIST declared)
    message(FATAL_ERROR "test ${t}: declare the targets it runs with fw_test_needs(${t} ...) (tests/CMakeLists.txt)")
  endif()
endforeach()
get_property(labels GLOBAL PROPERTY FW_TEST_LABELS)
list(REMOVE_DUPLICATES labels)
foreach(label ${labels})
  get_property(needs GLOBAL PROPERTY FW_TESTS_NEED_${label})
  list(REMOVE_DUPLICATES needs)
  add_custom_target(tests_${label})
  # A name that is not a target is a generate-time error (policy CMP0046), not a skip.
  if(needs)
    add_dependencies(tests_${label} ${needs})
  endif()
endforeach()
