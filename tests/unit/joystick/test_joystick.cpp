// ermctl joystick --device: recorded evdev streams replayed on their own time stamps (counted,
// not timed) against the exact frames they must make; the map's reader; a virtual uinput stick
// where the kernel has uinput.
#include <fcntl.h>
#include <libevdev/libevdev-uinput.h>
#include <libevdev/libevdev.h>
#include <poll.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <CppUTest/TestHarness.h>

#include "sim_board/apps/ermctl/joystick_input.hpp"

using ermjoy::JoyFrame;
using ermjoy::JoystickMap;
using ermjoy::ReplayResult;

namespace {

constexpr uint64_t kMs = 1000;
constexpr uint64_t kBaseUs = 1000ull * 1000000ull;  // records start at t = 1000 s: frames are relative

// A recorded stream, written as the kernel would: values, then SYN_REPORT.
struct Stream {
  std::vector<input_event> r;
  Stream& Raw(uint64_t t_us, uint16_t type, uint16_t code, int32_t value) {
    input_event ev{};
    ev.input_event_sec = static_cast<time_t>((kBaseUs + t_us) / 1000000);
    ev.input_event_usec = static_cast<suseconds_t>((kBaseUs + t_us) % 1000000);
    ev.type = type;
    ev.code = code;
    ev.value = value;
    r.push_back(ev);
    return *this;
  }
  Stream& Syn(uint64_t t) { return Raw(t, EV_SYN, SYN_REPORT, 0); }
  Stream& Key(uint64_t t, int32_t v) { return Raw(t, EV_KEY, BTN_TR, v).Syn(t); }
  Stream& Axis(uint64_t t, uint16_t code, int32_t v) { return Raw(t, EV_ABS, code, v).Syn(t); }
};

// The frame expected: time (ms), alpha, beta, rho, dead-man.
struct F {
  uint64_t t_ms;
  int a, b, r, dm;
};
F Stop(uint64_t t_ms) { return {t_ms, 0, 0, 0, 0}; }

// Every run, whatever its input: sequence numbers 1, 2, 3...; motion frames never closer than the
// period; the last frame a stop.
void CheckInvariants(const std::vector<JoyFrame>& got) {
  CHECK_FALSE(got.empty());
  uint64_t last_motion = 0;
  bool any_motion = false;
  for (size_t i = 0; i < got.size(); ++i) {
    LONGS_EQUAL(i + 1, got[i].cmd.seq);
    CHECK_TRUE(got[i].cmd.type == erm_master::HostCommandType::kJoystick);
    if (i > 0) CHECK_TRUE(got[i].t_us >= got[i - 1].t_us);
    if (got[i].cmd.deadman == 1) {
      if (any_motion) CHECK_TRUE(got[i].t_us - last_motion >= erm_master::kJoystickRepeatUs);
      last_motion = got[i].t_us;
      any_motion = true;
    }
  }
  const erm_master::HostCommand& last = got.back().cmd;
  LONGS_EQUAL(0, last.deadman);
  LONGS_EQUAL(0, last.joy_alpha + last.joy_beta + last.joy_rho);
}

void CheckFrames(const std::vector<F>& want, const std::vector<JoyFrame>& got) {
  CheckInvariants(got);
  LONGS_EQUAL(want.size(), got.size());
  for (size_t i = 0; i < want.size() && i < got.size(); ++i) {
    const erm_master::HostCommand& c = got[i].cmd;
    char where[96];
    std::snprintf(where, sizeof where, "frame %zu (want t %llu ms, got %llu us)", i,
                  static_cast<unsigned long long>(want[i].t_ms), static_cast<unsigned long long>(got[i].t_us));
    UNSIGNED_LONGLONGS_EQUAL_TEXT(want[i].t_ms * kMs, got[i].t_us, where);
    LONGS_EQUAL_TEXT(want[i].a, c.joy_alpha, where);
    LONGS_EQUAL_TEXT(want[i].b, c.joy_beta, where);
    LONGS_EQUAL_TEXT(want[i].r, c.joy_rho, where);
    LONGS_EQUAL_TEXT(want[i].dm, c.deadman, where);
  }
}

ReplayResult Run(const Stream& s) { return ermjoy::Replay(JoystickMap::Default(), s.r); }

}  // namespace

TEST_GROUP(JoystickReplay){};

// The default map: ABS_X (right +) to alpha (+ = left) with sign -1; ABS_Y (down +) to beta
// (+ = up) with sign -1; range -32768..32767, dead zone 0.1.  By hand (AxisMap's formula):
//   ABS_X -32768: x = -1 -> u = 1 -> alpha = +1 -> 127.
//   ABS_Y 16000: x = 16000.5 / 32767.5 = 0.488304; (0.488304 - 0.1) / 0.9 = 0.431449;
//                beta = -0.431449 * 127 = -54.8 -> -55.
TEST(JoystickReplay, DeflectHoldReleaseExactFrames) {
  Stream s;
  s.Raw(0, EV_KEY, BTN_TR, 1).Raw(0, EV_ABS, ABS_X, -32768).Syn(0);
  s.Axis(120 * kMs, ABS_Y, 16000);
  s.Key(230 * kMs, 0);
  const ReplayResult r = Run(s);
  // On the press at once, then every 50 ms with the state of that time; the release at once; the
  // end of the recording's stop.
  CheckFrames({{0, 127, 0, 0, 1}, {50, 127, 0, 0, 1}, {100, 127, 0, 0, 1}, {150, 127, -55, 0, 1}, {200, 127, -55, 0, 1},
               Stop(230), Stop(230)},
              r.frames);
  CHECK_TRUE(r.end == ermjoy::JoyEnd::kEndOfFile);
  LONGS_EQUAL(0, r.counters.Rejected());
  LONGS_EQUAL(7, r.counters.records);
}

// A stick streaming an event every millisecond: frames still every 50 ms, never faster.
TEST(JoystickReplay, FramesAtTheProtocolRateNotFaster) {
  Stream s;
  s.Key(0, 1);
  for (uint64_t t = 1; t <= 300; ++t) s.Axis(t * kMs, ABS_X, (t % 2) ? -32768 : 32767);
  const ReplayResult r = Run(s);
  LONGS_EQUAL(7 + 1, r.frames.size());  // 0, 50, ..., 300 ms and the end's stop
  CheckInvariants(r.frames);
  // A frame due at t carries the state before the events at t: at 0 ms the centre, at 50, 100 ...
  // 300 ms the odd millisecond before (-32768: alpha +127), never the even one's -127.
  LONGS_EQUAL(0, r.frames[0].cmd.joy_alpha);
  for (size_t i = 1; i <= 6; ++i) LONGS_EQUAL(127, r.frames[i].cmd.joy_alpha);
}

TEST(JoystickReplay, NoiseInsideTheDeadZoneIsNoMotion) {
  Stream s;
  s.Key(0, 1);
  // |x| <= 3000.5 / 32767.5 = 0.0916 < 0.1 on every axis.
  const int32_t noise[] = {3000, -3000, 1200, -2999, 0, 2500};
  for (uint64_t k = 0; k < 60; ++k) {
    const uint16_t code = k % 3 == 0 ? ABS_X : (k % 3 == 1 ? ABS_Y : ABS_RY);
    s.Axis((k + 1) * 5 * kMs, code, noise[k % 6]);
  }
  s.Key(310 * kMs, 0);
  const ReplayResult r = Run(s);
  CheckInvariants(r.frames);
  LONGS_EQUAL(7 + 2, r.frames.size());  // 0..300 ms held, the release, the end
  for (const JoyFrame& f : r.frames) LONGS_EQUAL(0, f.cmd.joy_alpha | f.cmd.joy_beta | f.cmd.joy_rho);
  LONGS_EQUAL(0, r.counters.Rejected());
}

// Unplugged (the recording ends) while held and deflected: the stop at the last record's time.
TEST(JoystickReplay, UnplugMidMotionStopsAtOnce) {
  Stream s;
  s.Raw(0, EV_KEY, BTN_TR, 1).Raw(0, EV_ABS, ABS_RY, -20000).Syn(0);  // rho: -(-0.567) -> +72
  s.Axis(120 * kMs, ABS_RY, -20000);
  const ReplayResult r = Run(s);
  CheckFrames({{0, 0, 0, 72, 1}, {50, 0, 0, 72, 1}, {100, 0, 0, 72, 1}, Stop(120)}, r.frames);
}

// The release stops on the key event itself, before its SYN_REPORT.
TEST(JoystickReplay, ReleaseStopsBeforeItsSynReport) {
  Stream s;
  s.Raw(0, EV_KEY, BTN_TR, 1).Raw(0, EV_ABS, ABS_X, 9830).Syn(0);  // alpha -28 (README example)
  s.Raw(75 * kMs, EV_KEY, BTN_TR, 0);
  s.Syn(90 * kMs);
  CheckFrames({{0, -28, 0, 0, 1}, {50, -28, 0, 0, 1}, Stop(75), Stop(90)}, Run(s).frames);
}

// A press just after a stop waits for the period from the stop: never two frames 50 ms apart...
// except that a stop never waits.
TEST(JoystickReplay, RepressWaitsForThePeriod) {
  Stream s;
  s.Key(0, 1).Key(10 * kMs, 0).Key(20 * kMs, 1).Key(100 * kMs, 0);
  CheckFrames({{0, 0, 0, 0, 1}, Stop(10), {60, 0, 0, 0, 1}, Stop(100), Stop(100)}, Run(s).frames);
}

TEST(JoystickReplay, PressWithoutSynReportIsNothingYet) {
  Stream s;
  s.Raw(0, EV_KEY, BTN_TR, 1).Raw(0, EV_ABS, ABS_X, -32768);
  s.Raw(200 * kMs, EV_MSC, MSC_SCAN, 7);
  const ReplayResult r = Run(s);
  CheckFrames({Stop(200)}, r.frames);
  LONGS_EQUAL(1, r.counters.ignored);
}

// An axis beyond its range: counted, the stop at once, and no motion (even back in range) until
// the dead-man is pressed again.
TEST(JoystickReplay, OutOfRangeAxisIsRejectedUntilRegrip) {
  Stream s;
  s.Key(0, 1);
  s.Axis(60 * kMs, ABS_X, 40000);
  s.Axis(80 * kMs, ABS_X, -32768);
  s.Axis(90 * kMs, ABS_Y, -40000);  // not moving: counted, no frame
  s.Key(150 * kMs, 0).Key(200 * kMs, 1);
  s.Key(260 * kMs, 0);
  const ReplayResult r = Run(s);
  CheckFrames({{0, 0, 0, 0, 1}, {50, 0, 0, 0, 1}, Stop(60), {200, 127, 0, 0, 1}, {250, 127, 0, 0, 1}, Stop(260), Stop(260)},
              r.frames);
  LONGS_EQUAL(2, r.counters.out_of_range);
  LONGS_EQUAL(2, r.counters.Rejected());
}

// The range's ends are in it; one beyond is not.
TEST(JoystickReplay, RangeBoundaries) {
  const struct {
    int32_t v;
    uint64_t rejected;
  } cases[] = {{-32768, 0}, {32767, 0}, {-32769, 1}, {32768, 1}, {INT32_MIN, 1}, {INT32_MAX, 1}};
  for (const auto& c : cases) {
    Stream s;
    s.Key(0, 1).Axis(10 * kMs, ABS_Y, c.v);
    LONGS_EQUAL(c.rejected, Run(s).counters.out_of_range);
  }
}

TEST(JoystickReplay, MalformedRecordsAreRejected) {
  struct Case {
    const char* what;
    input_event ev;
  };
  std::vector<Case> cases;
  Stream base;
  base.Raw(70 * kMs, EV_KEY, BTN_TR, 7);
  cases.push_back({"key value 7", base.r.back()});
  base.Raw(70 * kMs, EV_MAX + 1, 0, 0);
  cases.push_back({"type beyond EV_MAX", base.r.back()});
  base.Raw(70 * kMs, EV_SYN, SYN_REPORT, 0);
  base.r.back().input_event_usec = 1000000;
  cases.push_back({"usec 1e6", base.r.back()});
  base.Raw(70 * kMs, EV_SYN, SYN_REPORT, 0);
  base.r.back().input_event_sec = -1;
  cases.push_back({"negative time", base.r.back()});
  base.Raw(30 * kMs, EV_SYN, SYN_REPORT, 0);  // before the 60 ms record: time going back
  cases.push_back({"time backwards", base.r.back()});
  for (const Case& c : cases) {
    Stream s;
    s.Raw(0, EV_KEY, BTN_TR, 1).Raw(0, EV_ABS, ABS_X, -32768).Syn(0);
    s.Axis(60 * kMs, ABS_X, -32768);
    s.r.push_back(c.ev);
    s.Axis(100 * kMs, ABS_X, -32768);  // still no motion: the dead-man was not pressed again
    const ReplayResult r = Run(s);
    // The stop at the bad record (a record with a bad time is placed at the last good time).
    const uint64_t stop_ms = std::strstr(c.what, "time") != nullptr || std::strstr(c.what, "usec") ? 60 : 70;
    UT_PRINT(c.what);
    CheckFrames({{0, 127, 0, 0, 1}, {50, 127, 0, 0, 1}, Stop(stop_ms), Stop(100)}, r.frames);
    LONGS_EQUAL(1, r.counters.malformed);
  }
}

// A file cut inside a record: the records before it are played, the partial one is counted and
// the input ends there with the stop.
TEST(JoystickReplay, TruncatedRecordEndsTheInput) {
  Stream s;
  s.Raw(0, EV_KEY, BTN_TR, 1).Raw(0, EV_ABS, ABS_X, -32768).Syn(0);
  s.Axis(120 * kMs, ABS_X, -32768);
  std::vector<uint8_t> bytes(s.r.size() * sizeof(input_event) + 10);
  std::memcpy(bytes.data(), s.r.data(), s.r.size() * sizeof(input_event));
  const ReplayResult r = ermjoy::Replay(JoystickMap::Default(), bytes.data(), bytes.size());
  CheckFrames({{0, 127, 0, 0, 1}, {50, 127, 0, 0, 1}, {100, 127, 0, 0, 1}, Stop(120)}, r.frames);
  CHECK_TRUE(r.end == ermjoy::JoyEnd::kTruncated);
  LONGS_EQUAL(10, r.counters.truncated_bytes);
  LONGS_EQUAL(1, r.counters.Rejected());
  // The same records whole: the same frames, a clean end.
  const ReplayResult whole = ermjoy::Replay(JoystickMap::Default(), bytes.data(), bytes.size() - 10);
  CHECK_TRUE(whole.end == ermjoy::JoyEnd::kEndOfFile);
  LONGS_EQUAL(r.frames.size(), whole.frames.size());
}

// SYN_DROPPED: the kernel lost events; the stop, and everything up to the next SYN_REPORT is
// stale (a press inside it does not count).
TEST(JoystickReplay, SynDroppedStopsAndDiscardsTheStaleFrame) {
  Stream s;
  s.Raw(0, EV_KEY, BTN_TR, 1).Raw(0, EV_ABS, ABS_X, -32768).Syn(0);
  s.Raw(70 * kMs, EV_SYN, SYN_DROPPED, 0);
  s.Raw(71 * kMs, EV_KEY, BTN_TR, 1).Raw(71 * kMs, EV_ABS, ABS_X, 40000).Syn(71 * kMs);
  s.Axis(150 * kMs, ABS_X, 0);
  const ReplayResult r = Run(s);
  CheckFrames({{0, 127, 0, 0, 1}, {50, 127, 0, 0, 1}, Stop(70), Stop(150)}, r.frames);
  LONGS_EQUAL(1, r.counters.dropped);
  LONGS_EQUAL(0, r.counters.out_of_range);  // inside the dropped frame: discarded, not judged
}

TEST(JoystickReplay, EmptyInputIsOneStop) {
  const ReplayResult r = ermjoy::Replay(JoystickMap::Default(), nullptr, 0);
  CheckFrames({Stop(0)}, r.frames);
}

TEST_GROUP(JoystickMapper){};

// Live input: a process late by more than a period sends one frame, not a burst.
TEST(JoystickMapper, LateRepeatIsOneFrameNotABurst) {
  ermjoy::JoystickMapper m(JoystickMap::Default());
  std::vector<JoyFrame> out;
  Stream s;
  s.Key(0, 1);
  for (const input_event& ev : s.r) m.Event(ev, 0, &out);
  LONGS_EQUAL(1, out.size());
  m.Advance(500 * kMs, &out);
  LONGS_EQUAL(2, out.size());
  UNSIGNED_LONGLONGS_EQUAL(500 * kMs, out[1].t_us);
  UNSIGNED_LONGLONGS_EQUAL(550 * kMs, m.NextDue());
  m.Advance(549 * kMs, &out);
  LONGS_EQUAL(2, out.size());
  m.End(560 * kMs, ermjoy::JoyEnd::kDeviceGone, &out);
  m.End(570 * kMs, ermjoy::JoyEnd::kDeviceGone, &out);  // once
  LONGS_EQUAL(3, out.size());
  LONGS_EQUAL(0, out[2].cmd.deadman);
  UNSIGNED_LONGLONGS_EQUAL(UINT64_MAX, m.NextDue());
}

TEST_GROUP(JoystickMap){};

// The formula by hand at a few points (README's example: 9830 -> -0.2222).
TEST(JoystickMap, AxisDeflectionByHand) {
  ermjoy::AxisMap a;  // -32768..32767, dead zone 0.1, sign +1
  a.mapped = true;
  DOUBLES_EQUAL(0.0, ermjoy::AxisDeflection(a, 3276), 0.0);  // x = 0.09999 inside the zone
  DOUBLES_EQUAL((3277.5 / 32767.5 - 0.1) / 0.9, ermjoy::AxisDeflection(a, 3277), 1e-12);
  DOUBLES_EQUAL(0.222230699, ermjoy::AxisDeflection(a, 9830), 1e-8);
  DOUBLES_EQUAL(1.0, ermjoy::AxisDeflection(a, 32767), 1e-12);
  DOUBLES_EQUAL(-1.0, ermjoy::AxisDeflection(a, -32768), 1e-12);
  a.sign = -1;
  a.scale = 0.5;
  DOUBLES_EQUAL(-0.5, ermjoy::AxisDeflection(a, 32767), 1e-12);
  // A 0..255 axis (a cheap stick): centre 127.5.
  a.sign = 1;
  a.scale = 1.0;
  a.min = 0;
  a.max = 255;
  a.dead_zone = 0.0;
  DOUBLES_EQUAL(1.0, ermjoy::AxisDeflection(a, 255), 1e-12);
  DOUBLES_EQUAL(0.5 / 127.5, ermjoy::AxisDeflection(a, 128), 1e-12);
}

TEST(JoystickMap, FileIsReadStrictly) {
  JoystickMap m;
  ermjoy::MapError err;
  CHECK_TRUE(ermjoy::ParseMapText(R"({"deadman": "BTN_TRIGGER",
      "alpha": {"axis": "ABS_Z", "sign": -1, "scale": 0.5, "dead_zone": 0.2, "min": 0, "max": 1023},
      "rho": {"axis": 5}})",
                                  &m, &err));
  CHECK_TRUE(m.axis[ermjoy::kAlpha].mapped);
  LONGS_EQUAL(ABS_Z, m.axis[ermjoy::kAlpha].code);
  LONGS_EQUAL(-1, m.axis[ermjoy::kAlpha].sign);
  DOUBLES_EQUAL(0.5, m.axis[ermjoy::kAlpha].scale, 0.0);
  DOUBLES_EQUAL(0.2, m.axis[ermjoy::kAlpha].dead_zone, 0.0);
  LONGS_EQUAL(1023, m.axis[ermjoy::kAlpha].max);
  CHECK_TRUE(m.axis[ermjoy::kAlpha].range_given);
  CHECK_FALSE(m.axis[ermjoy::kBeta].mapped);  // not in the file: not mapped
  LONGS_EQUAL(ABS_RZ, m.axis[ermjoy::kRho].code);
  CHECK_FALSE(m.axis[ermjoy::kRho].range_given);
  LONGS_EQUAL(BTN_TRIGGER, m.deadman);

  const char* bad[][2] = {
      {R"({"alpha": {"axis": "ABS_NOPE"}})", "alpha.axis: unknown axis ABS_NOPE"},
      {R"({"alpha": {"axis": "BTN_TR"}})", "alpha.axis: unknown axis BTN_TR"},
      {R"({"alpha": {"axis": 64}})", "alpha.axis"},
      {R"({"alpha": {"axis": "ABS_X", "sign": 0}})", "alpha.sign"},
      {R"({"alpha": {"axis": "ABS_X", "sign": 2}})", "alpha.sign"},
      {R"({"alpha": {"axis": "ABS_X", "scale": 0}})", "alpha.scale"},
      {R"({"alpha": {"axis": "ABS_X", "scale": 1.5}})", "alpha.scale"},
      {R"({"alpha": {"axis": "ABS_X", "scale": 1e400}})", "alpha.scale"},
      {R"({"alpha": {"axis": "ABS_X", "dead_zone": 0.6}})", "alpha.dead_zone"},
      {R"({"alpha": {"axis": "ABS_X", "dead_zone": -0.1}})", "alpha.dead_zone"},
      {R"({"alpha": {"axis": "ABS_X", "min": 5, "max": 5}})", "alpha.max"},
      {R"({"alpha": {"axis": "ABS_X", "min": 5}})", "alpha: give min and max together"},
      {R"({"alpha": {"axis": "ABS_X", "min": 0.5, "max": 5}})", "alpha.min"},
      {R"({"alpha": {"axis": "ABS_X", "sing": 1}})", "sing"},
      {R"({"alpha": {"axis": "ABS_X"}, "alpha": {"axis": "ABS_Y"}})", "duplicate key"},
      {R"({"alpha": {"axis": "ABS_X"}, "beta": {"axis": "ABS_X"}})", "beta and alpha both use ABS_X"},
      {R"({"deadman": "BTN_NOPE", "alpha": {"axis": "ABS_X"}})", "deadman: unknown button BTN_NOPE"},
      {R"({"deadman": "BTN_TR"})", "no axis mapped"},
      {R"({"gamma": {"axis": "ABS_X"}})", "gamma"},
      {R"([1, 2])", "(top level)"},
  };
  for (const auto& b : bad) {
    JoystickMap untouched = JoystickMap::Default();
    err.message.clear();
    CHECK_FALSE_TEXT(ermjoy::ParseMapText(b[0], &untouched, &err), b[0]);
    CHECK_TEXT(err.message.find(b[1]) != std::string::npos, (std::string(b[0]) + " -> " + err.message).c_str());
    LONGS_EQUAL(ABS_X, untouched.axis[ermjoy::kAlpha].code);  // a refused map changes nothing
  }
}

TEST(JoystickMap, CommandLineSpecs) {
  ermjoy::AxisMap a;
  ermjoy::MapError err;
  CHECK_TRUE(ermjoy::ParseAxisSpec("-ABS_RY", &a, &err));
  LONGS_EQUAL(ABS_RY, a.code);
  LONGS_EQUAL(-1, a.sign);
  CHECK_TRUE(ermjoy::ParseAxisSpec("ABS_HAT0X", &a, &err));
  LONGS_EQUAL(ABS_HAT0X, a.code);
  LONGS_EQUAL(1, a.sign);
  CHECK_TRUE(ermjoy::ParseAxisSpec("none", &a, &err));
  CHECK_FALSE(a.mapped);
  CHECK_FALSE(ermjoy::ParseAxisSpec("ABS_Q", &a, &err));
  CHECK_FALSE(ermjoy::ParseAxisSpec("--ABS_X", &a, &err));
  CHECK_FALSE(ermjoy::ParseAxisSpec("", &a, &err));
  CHECK_FALSE(ermjoy::ParseAxisSpec("99", &a, &err));  // beyond ABS_MAX
  uint16_t code = 0;
  CHECK_TRUE(ermjoy::ParseButton("BTN_SOUTH", &code, &err));
  LONGS_EQUAL(BTN_SOUTH, code);
  CHECK_FALSE(ermjoy::ParseButton("ABS_X", &code, &err));
  JoystickMap m = JoystickMap::Default();
  m.axis[ermjoy::kBeta].scale = std::nan("");
  CHECK_FALSE(ermjoy::CheckMap(m, &err));
  m = JoystickMap::Default();
  m.axis[ermjoy::kRho].dead_zone = std::nan("");
  CHECK_FALSE(ermjoy::CheckMap(m, &err));
  CHECK_TRUE(ermjoy::CheckMap(JoystickMap::Default(), &err));
}

TEST_GROUP(JoystickUinput){};

// A virtual stick through the kernel's uinput, read by the same LiveInput as a real one; then
// unplugged (the device destroyed): the stop.  Skipped, and said so, where there is no uinput
// (containers, User-Mode Linux, most CI machines).
TEST(JoystickUinput, VirtualDeviceDeflectAndUnplug) {
  const int ufd = open("/dev/uinput", O_RDWR | O_CLOEXEC);
  if (ufd < 0) {
    std::printf("\n  JoystickUinput: SKIPPED: no /dev/uinput here (%s)\n", std::strerror(errno));
    return;
  }
  libevdev* proto = libevdev_new();
  libevdev_set_name(proto, "ermctl test stick");
  input_absinfo info{};
  info.minimum = -32768;
  info.maximum = 32767;
  for (unsigned code : {ABS_X, ABS_Y, ABS_RY}) libevdev_enable_event_code(proto, EV_ABS, code, &info);
  libevdev_enable_event_code(proto, EV_KEY, BTN_TR, nullptr);
  libevdev_uinput* ui = nullptr;
  const int rc = libevdev_uinput_create_from_device(proto, ufd, &ui);
  libevdev_free(proto);
  if (rc < 0) {
    close(ufd);
    std::printf("\n  JoystickUinput: SKIPPED: uinput refused the device (%s)\n", std::strerror(-rc));
    return;
  }
  const char* node = libevdev_uinput_get_devnode(ui);
  JoystickMap map = JoystickMap::Default();
  std::string err;
  std::unique_ptr<ermjoy::LiveInput> in;
  for (int tries = 0; node != nullptr && !in && tries < 50; ++tries) {  // udev may still be making the node
    in = ermjoy::LiveInput::Open(node, false, &map, &err);
    if (!in) usleep(20000);
  }
  if (!in) {
    libevdev_uinput_destroy(ui);
    close(ufd);
    FAIL(("cannot open the virtual device: " + err).c_str());
  }
  ermjoy::JoystickMapper m(map);
  std::vector<JoyFrame> out;
  libevdev_uinput_write_event(ui, EV_KEY, BTN_TR, 1);
  libevdev_uinput_write_event(ui, EV_ABS, ABS_X, -32768);
  libevdev_uinput_write_event(ui, EV_SYN, SYN_REPORT, 0);
  // Simulated time: the frames depend on the events, not on when they arrive.
  for (int i = 0; i < 50 && out.empty(); ++i) {
    pollfd p{in->fd(), POLLIN, 0};
    poll(&p, 1, 100);
    CHECK_TRUE(in->ReadAvailable(&m, 0, &out));
  }
  LONGS_EQUAL(1, out.size());
  LONGS_EQUAL(127, out[0].cmd.joy_alpha);
  LONGS_EQUAL(1, out[0].cmd.deadman);
  libevdev_uinput_destroy(ui);
  close(ufd);
  bool live = true;
  for (int i = 0; i < 50 && live; ++i) {
    pollfd p{in->fd(), POLLIN, 0};
    poll(&p, 1, 100);
    live = in->ReadAvailable(&m, 10 * kMs, &out);
  }
  CHECK_FALSE(live);
  CHECK_TRUE(m.end() == ermjoy::JoyEnd::kDeviceGone);
  LONGS_EQUAL(0, out.back().cmd.deadman);
}
