// ermctl joystick end to end: a recorded evdev stream (a file of struct input_event records) ->
// `ermctl --bus vcan0 joystick --device FILE` -> the frames seen on the bus, byte for byte the
// ones ermjoy::Replay computes from the same records (counted, not timed).
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include <CppUTest/TestHarness.h>

#include "firmware/apps/erm_host_protocol.hpp"
#include "sim_board/apps/ermctl/joystick_input.hpp"
#include "tests/hil/hil_support.hpp"

namespace {

input_event Ev(uint64_t t_ms, uint16_t type, uint16_t code, int32_t value) {
  input_event ev{};
  ev.input_event_sec = static_cast<time_t>(50 + t_ms / 1000);
  ev.input_event_usec = static_cast<suseconds_t>((t_ms % 1000) * 1000);
  ev.type = type;
  ev.code = code;
  ev.value = value;
  return ev;
}

}  // namespace

TEST_GROUP(JoystickBus){};

// Deflect and hold, release, re-grip with another deflection, noise in the dead zone, and the
// recording's end (an unplug) while moving.
TEST(JoystickBus, ReplayedStreamBecomesTheExactFramesOnTheBus) {
  std::vector<input_event> r = {
      Ev(0, EV_KEY, BTN_TR, 1), Ev(0, EV_ABS, ABS_X, -32768), Ev(0, EV_SYN, SYN_REPORT, 0),
      Ev(120, EV_ABS, ABS_Y, 16000), Ev(120, EV_SYN, SYN_REPORT, 0),
      Ev(230, EV_KEY, BTN_TR, 0), Ev(230, EV_SYN, SYN_REPORT, 0),
      Ev(300, EV_KEY, BTN_TR, 1), Ev(300, EV_ABS, ABS_X, 1000), Ev(300, EV_ABS, ABS_RY, -20000),
      Ev(300, EV_SYN, SYN_REPORT, 0),
      Ev(340, EV_ABS, ABS_X, -2000), Ev(340, EV_SYN, SYN_REPORT, 0),
      Ev(420, EV_ABS, ABS_Y, 0), Ev(420, EV_SYN, SYN_REPORT, 0),
  };
  char path[] = "/tmp/hil_joystick_XXXXXX";
  const int fd = mkstemp(path);
  CHECK_TRUE(fd >= 0);
  CHECK_TRUE(write(fd, r.data(), r.size() * sizeof(input_event)) == static_cast<ssize_t>(r.size() * sizeof(input_event)));
  close(fd);
  const ermjoy::ReplayResult want = ermjoy::Replay(ermjoy::JoystickMap::Default(), r);

  sim::SocketCanPort port;
  std::string err;
  CHECK_TEXT(port.Open(hil::Interface(), &err), err.c_str());
  const sim::CanFilter filter{static_cast<uint16_t>(erm_master::kHostCommandCobBase + 1), 0x7FF};
  port.SetFilters(&filter, 1);
  hil::Drain(&port);
  int status = -1;
  const std::string out = hil::RunCommand(
      hil::BinPath("ermctl") + " --bus " + hil::Interface() + " joystick --device " + path + " 2>&1", &status);
  unlink(path);
  LONGS_EQUAL_TEXT(0, status, out.c_str());
  CHECK_TEXT(out.find("\"end\":\"end_of_file\"") != std::string::npos, out.c_str());

  std::vector<hal::CanFrame> seen;
  hal::CanFrame f;
  while (hil::WaitFor(&port, filter.id, &f, 200000)) seen.push_back(f);
  LONGS_EQUAL_TEXT(want.frames.size(), seen.size(), out.c_str());
  for (size_t i = 0; i < seen.size() && i < want.frames.size(); ++i) {
    const hal::CanFrame w = erm_master::EncodeHostCommand(1, want.frames[i].cmd);
    LONGS_EQUAL(8, seen[i].dlc);
    MEMCMP_EQUAL(w.data, seen[i].data, 8);
  }
  // What the stream stands for: moving left at full rate, then up, the stop at the release;
  // re-gripped, in towards rho with alpha in the dead zone; the last frame the stop.
  CHECK_TRUE(want.frames.size() >= 10);
  LONGS_EQUAL(127, want.frames[0].cmd.joy_alpha);
  LONGS_EQUAL(0, want.frames.back().cmd.deadman);
}
