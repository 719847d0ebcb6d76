# board/: real targets.  Startup, linker scripts, register-level drivers behind hal/.
add_library(board_common STATIC common/startup.cpp common/runtime.cpp)
target_include_directories(board_common PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(board_common PRIVATE ${FW_WARNINGS})

# fw_image(NAME LINKER_SCRIPT script SOURCES ... LIBS ...)
# An ELF with a map file, a size report and a -fstack-usage worst-case stack figure.
function(fw_image name)
  cmake_parse_arguments(I "" "LINKER_SCRIPT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${I_SOURCES})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf")
  target_link_libraries(${name} PRIVATE -Wl,--whole-archive board_common -Wl,--no-whole-archive ${I_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${FW_WARNINGS})
  target_link_options(${name} PRIVATE -L${PROJECT_SOURCE_DIR}/board/common -T${I_LINKER_SCRIPT} -Wl,-Map=${CMAKE_BINARY_DIR}/bin/${name}.map
                      -Wl,--print-memory-usage)
  # Relink (and so re-report) when the linker script or the report tools change.
  set_target_properties(${name} PROPERTIES LINK_DEPENDS
    "${I_LINKER_SCRIPT};${PROJECT_SOURCE_DIR}/tools/image-report;${PROJECT_SOURCE_DIR}/tools/stack_usage.py")
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${CMAKE_SIZE} --format=berkeley $<TARGET_FILE:${name}>
    COMMAND ${PROJECT_SOURCE_DIR}/tools/image-report $<TARGET_FILE:${name}> ${CMAKE_BINARY_DIR}
    VERBATIM)
endfunction()





if(FW_BOARD STREQUAL "mps2_an386")
  add_subdirectory(mps2_an386)
elseif(FW_BOARD STREQUAL "stm32f4")
  add_subdirectory(stm32f4)
endif()
