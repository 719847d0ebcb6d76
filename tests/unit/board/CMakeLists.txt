# STM32F4 register-level drivers on the host: the driver sources from board/stm32f4 (the
# board/ tree itself is target-only) compiled with the firmware warnings, each test pointing
# a driver at a zero-initialised fake register block.
set(STM32F4_DIR ${PROJECT_SOURCE_DIR}/board/stm32f4)
add_library(stm32f4_drivers_host STATIC
  ${STM32F4_DIR}/clock_tree.cpp ${STM32F4_DIR}/bxcan.cpp ${STM32F4_DIR}/hbridge_pwm.cpp
  ${STM32F4_DIR}/timer_encoder.cpp ${STM32F4_DIR}/iwdg.cpp ${STM32F4_DIR}/gpio.cpp
  ${STM32F4_DIR}/dwt_counter.cpp ${STM32F4_DIR}/board_pins.cpp ${STM32F4_DIR}/systick_tick.cpp)
target_include_directories(stm32f4_drivers_host PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stm32f4_drivers_host PUBLIC hal fw_core)
target_compile_options(stm32f4_drivers_host PRIVATE ${FW_WARNINGS})

fw_test(unit_board LABEL unit
        SOURCES test_clock_tree.cpp test_bxcan.cpp test_hbridge_pwm.cpp test_timer_encoder.cpp
                test_iwdg.cpp test_gpio.cpp test_dwt.cpp test_board_pins.cpp test_systick.cpp
                test_drive_on_stm32f4.cpp
        LIBS stm32f4_drivers_host fw_joint fw_canopen)
