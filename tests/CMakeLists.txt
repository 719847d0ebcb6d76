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

# fw_test(NAME LABEL label SOURCES ... LIBS ...)
function(fw_test name)
  cmake_parse_arguments(T "" "LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:test_main>)
  target_link_libraries(${name} PRIVATE cpputest ${T_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -Wall -Wextra -Werror)
  add_test(NAME ${name} COMMAND ${name} -c -v)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS ${T_LABEL} TIMEOUT ${T_TIMEOUT})
endfunction()

add_subdirectory(unit)
add_subdirectory(sim)
add_subdirectory(cli)
if(NOT FW_SANITIZE)
  add_subdirectory(target)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/hil/CMakeLists.txt)
    add_subdirectory(hil)
  endif()
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/voice/CMakeLists.txt)
  add_subdirectory(voice)
endif()
