# ermctl joystick --device: replayed evdev streams, the map reader, a uinput stick where the
# kernel has uinput (skipped, and said so, where it has not).
fw_test(unit_joystick LABEL unit SOURCES test_joystick.cpp LIBS ermctl_joystick)
