# Host executables of the virtual board.  Each robot's part of `kin` lives in kin/kin_<robot>.cpp;
# each other app in its own folder; node_runtime/ is the library the node executables share.
find_package(nlohmann_json 3 REQUIRED)
# CLI11 (Debian libcli11-dev): every executable's command line, through cli/cli.hpp.
find_package(CLI11 REQUIRED)
add_library(sim_cli INTERFACE)
target_include_directories(sim_cli INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(sim_cli INTERFACE CLI11::CLI11)

set(KIN_SOURCES kin/kin_main.cpp)
set(KIN_LIBS fw_core)
foreach(robot erm pa10 giru)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/kin/kin_${robot}.cpp AND TARGET fw_${robot})
    list(APPEND KIN_SOURCES kin/kin_${robot}.cpp)
    list(APPEND KIN_LIBS fw_${robot})
    string(TOUPPER ${robot} R)
    list(APPEND KIN_DEFS KIN_HAS_${R}=1)
  endif()
endforeach()
add_executable(kin ${KIN_SOURCES})
target_link_libraries(kin PRIVATE ${KIN_LIBS} sim_cli nlohmann_json::nlohmann_json)
target_compile_definitions(kin PRIVATE ${KIN_DEFS})
target_include_directories(kin PRIVATE ${PROJECT_SOURCE_DIR})

# The node executables' shared runtime first: the app folders test for its target.
add_subdirectory(node_runtime)
file(GLOB app_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${app_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt AND NOT dir STREQUAL ${CMAKE_CURRENT_SOURCE_DIR}/node_runtime)
    add_subdirectory(${dir})
  endif()
endforeach()
