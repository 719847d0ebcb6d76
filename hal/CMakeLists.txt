# hal/: pure interfaces, no implementation.  Boards (board/, sim_board/) implement them.
fw_library(hal)
fw_header_check(hal clock.hpp encoder.hpp pwm.hpp can_port.hpp watchdog.hpp digital_io.hpp)
