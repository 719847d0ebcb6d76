# Shared build rules.  firmware/ and hal/ code gets the strict warning set; everything
# that runs on the target also gets no exceptions and no RTTI.

set(FW_WARNINGS -Wall -Wextra -Werror -Wconversion -Wdouble-promotion -Wshadow)
# Every other host target (virtual board, apps, tests): set once by fw_host_warnings below.
set(FW_HOST_WARNINGS -Wall -Wextra -Werror)

# Reproducible floating point between host and target: no fused multiply-add contraction,
# so the host build and the Cortex-M4F build compute the same trajectories.
add_compile_options(-ffp-contract=off)

if(FW_SANITIZE AND FW_SANITIZE_THREAD)
  message(FATAL_ERROR "FW_SANITIZE (ASan) and FW_SANITIZE_THREAD (TSan) cannot be combined")
endif()
if(FW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FW_SANITIZE_THREAD)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Eigen is header-only; we take it from the host's /usr/include/eigen3 for every build
# (it is the same code on the target).  SYSTEM keeps its headers out of -Werror.
find_path(EIGEN3_INCLUDE_DIR Eigen/Core PATH_SUFFIXES eigen3 PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
add_library(eigen INTERFACE)
target_include_directories(eigen SYSTEM INTERFACE ${EIGEN3_INCLUDE_DIR})
target_compile_definitions(eigen INTERFACE EIGEN_MPL2_ONLY)
if(NOT FW_BOARD STREQUAL "host")
  # On target Eigen must never reach the heap, and its asserts would pull in stdio.
  target_compile_definitions(eigen INTERFACE EIGEN_NO_MALLOC EIGEN_NO_DEBUG EIGEN_DONT_VECTORIZE)
endif()

# fw_library(NAME SOURCES... [DEPS libs...])
# A firmware library: built for host and target alike with the firmware warnings.
function(fw_library name)
  cmake_parse_arguments(FW "" "" "SOURCES;DEPS" ${ARGN})
  if(FW_SOURCES)
    add_library(${name} STATIC ${FW_SOURCES})
    target_compile_options(${name} PRIVATE ${FW_WARNINGS})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${FW_DEPS})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${FW_DEPS})
  endif()
endfunction()

# fw_host_warnings(DIR): FW_HOST_WARNINGS on every target compiled in DIR and below, so no
# host target can be added without them (the top-level CMakeLists.txt calls it for the host
# build, once every directory is read).  Firmware libraries keep their stricter set on top.
function(fw_host_warnings dir)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t ${targets})
    get_target_property(type ${t} TYPE)
    if(type MATCHES "^(EXECUTABLE|STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY)$")
      target_compile_options(${t} PRIVATE ${FW_HOST_WARNINGS})
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirs})
    fw_host_warnings(${sub})
  endforeach()
endfunction()

# Headers of a firmware library are also compiled once with the strict warnings on their
# own, so a header-only module cannot hide warnings from -Werror.
function(fw_header_check name)
  set(src ${CMAKE_CURRENT_BINARY_DIR}/${name}_header_check.cpp)
  set(content "")
  foreach(h ${ARGN})
    string(APPEND content "#include \"${CMAKE_CURRENT_SOURCE_DIR}/${h}\"\n")
  endforeach()
  file(WRITE ${src}.in "${content}")
  configure_file(${src}.in ${src} COPYONLY)
  add_library(${name}_header_check OBJECT ${src})
  target_compile_options(${name}_header_check PRIVATE ${FW_WARNINGS})
  target_link_libraries(${name}_header_check PRIVATE ${name})
endfunction()
