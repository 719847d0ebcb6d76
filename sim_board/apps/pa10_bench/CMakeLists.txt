# Host benchmark: one PA10 IK step (Jacobian, decomposition, damping, null space) against
# Orocos KDL's ChainIkSolverVel_wdls on the same chain.  KDL and Google Benchmark are
# benchmark-only dependencies (never linked into firmware).
find_package(benchmark QUIET)
find_package(orocos_kdl QUIET)
if(benchmark_FOUND AND orocos_kdl_FOUND)
  add_executable(pa10_bench pa10_bench.cpp)
  target_link_libraries(pa10_bench PRIVATE fw_pa10 benchmark::benchmark ${orocos_kdl_LIBRARIES})
  target_include_directories(pa10_bench PRIVATE ${PROJECT_SOURCE_DIR} ${orocos_kdl_INCLUDE_DIRS})
  target_compile_options(pa10_bench PRIVATE -Wall -Wextra -Werror)
else()
  message(STATUS "pa10_bench skipped (needs libbenchmark-dev and liborocos-kdl-dev)")
endif()
