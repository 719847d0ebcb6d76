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
  list(APPEND KIN_SOURCES kin/kin_${robot}.cpp)
  list(APPEND KIN_LIBS fw_${robot})
  string(TOUPPER ${robot} R)
  list(APPEND KIN_DEFS KIN_HAS_${R}=1)
endforeach()
add_executable(kin ${KIN_SOURCES})
target_link_libraries(kin PRIVATE ${KIN_LIBS} sim_cli nlohmann_json::nlohmann_json)
target_compile_definitions(kin PRIVATE ${KIN_DEFS})
target_include_directories(kin PRIVATE ${PROJECT_SOURCE_DIR})

# Every app folder, listed: a renamed or missing one is a configure error, not a target and
# its tests silently gone.  (pa10_campaign/ is built from pa10_sim/CMakeLists.txt.)
foreach(dir node_runtime can_nodes erm_master_node erm_robot erm_sim ermctl ermvoice giru_sim
            joint_demo pa10_bench pa10_sim)
  add_subdirectory(${dir})
endforeach()
