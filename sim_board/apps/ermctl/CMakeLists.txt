# ermctl: command-line CANopen client for the ERM's bus (see ermctl_main.cpp).
if(NOT TARGET fw_canopen OR NOT TARGET fw_erm_master)
  return()
endif()
add_executable(ermctl ermctl_main.cpp)
target_link_libraries(ermctl PRIVATE fw_canopen fw_erm_master sim_can sim_can_json sim_cli nlohmann_json::nlohmann_json)
target_include_directories(ermctl PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(ermctl PRIVATE -Wall -Wextra -Werror)
