# node_runtime: what the node executables share (host only): the command line, the signals, the
# SocketCAN socket with the node's acceptance filters, and the CLOCK_MONOTONIC pacing (RunLoop,
# PacedSocketPort) or free-run; NodeProcess puts them together for a main().
add_library(node_runtime STATIC node_runtime.cpp node_process.cpp)
target_include_directories(node_runtime PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(node_runtime PUBLIC sim_can fw_core hal sim_cli)
target_compile_options(node_runtime PRIVATE ${FW_WARNINGS})
