# STM32F405/F407 images (168 MHz Cortex-M4F).
add_library(stm32f4_board STATIC dwt_counter.cpp systick_tick.cpp)
target_include_directories(stm32f4_board PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stm32f4_board PUBLIC hal)
target_compile_options(stm32f4_board PRIVATE ${FW_WARNINGS})

# Register-level drivers behind hal/ (RM0090 names in rm0090.hpp).  The same sources are
# compiled for the host by tests/unit/board against fake register blocks; can1_irq.cpp is
# the target-only vector-table glue.  The DWT counter and SysTick tick come from stm32f4_board.
add_library(stm32f4_drivers STATIC clock_tree.cpp bxcan.cpp hbridge_pwm.cpp timer_encoder.cpp iwdg.cpp
            gpio.cpp board_pins.cpp can1_irq.cpp)
target_include_directories(stm32f4_drivers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stm32f4_drivers PUBLIC stm32f4_board hal fw_core)
target_compile_options(stm32f4_drivers PRIVATE ${FW_WARNINGS})

set(STM32F4_LD ${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld)

# Self-test image: the joint loop servoing the on-chip motor model through the 1 rad step,
# scheduled by the real 10 kHz SysTick tick and timed by the DWT cycle counter.  Results stay
# in RAM (g_selftest) for a debugger: `arm-none-eabi-gdb -ex 'print g_selftest'`.
fw_image(joint_selftest_stm32f4 LINKER_SCRIPT ${STM32F4_LD} SOURCES joint_selftest.cpp
         LIBS stm32f4_board sim_joint_demo)

# Driver bring-up image: every driver above on the joint-drive pin map (CAN in loopback).
fw_image(drivers_bringup_stm32f4 LINKER_SCRIPT ${STM32F4_LD} SOURCES drivers_bringup.cpp
         LIBS stm32f4_drivers)

# Node images.  The stack reservation (NODE_STACK_SIZE, linked at the top of SRAM) is sized
# from tools/image-report's worst-case figure with margin; see README.md "Node images".
set(STM32F4_NODE_LD ${CMAKE_CURRENT_SOURCE_DIR}/stm32f405_node.ld)
fw_image(erm_master_stm32f4 LINKER_SCRIPT ${STM32F4_NODE_LD} SOURCES erm_master_main.cpp
         LIBS stm32f4_drivers fw_erm_master)
target_link_options(erm_master_stm32f4 PRIVATE -Wl,--defsym=NODE_STACK_SIZE=8192)
fw_image(joint_drive_stm32f4 LINKER_SCRIPT ${STM32F4_NODE_LD} SOURCES joint_drive_main.cpp
         LIBS stm32f4_drivers fw_canopen)
target_link_options(joint_drive_stm32f4 PRIVATE -Wl,--defsym=NODE_STACK_SIZE=3072)
