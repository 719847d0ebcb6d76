#pragma once
// Host only: a Linux evdev joystick or gamepad (or a file / pipe of its raw `struct
// input_event` records) to the ERM master's joystick frames (host command type 2, 0x201,
// firmware/apps/erm_host_protocol.hpp).  Used by `ermctl joystick --device`.
//
// Semantics (README "ermctl joystick"):
//   * Three axes of the device map to the alpha, beta, rho rates, each with its code, sign,
//     scale, raw range and dead zone (JoystickMap).  One button is the dead-man.
//   * Events take effect at the SYN_REPORT that closes their evdev frame, except a dead-man
//     release, which stops at once.
//   * While the dead-man is held, a frame goes out at once on the press (or one repeat period
//     after the previous frame, whichever is later), then every kJoystickRepeatUs, never
//     faster, each with the deflections current at that time.
//   * The joystick stop (dead-man released, zero deflections) goes out at once, without
//     waiting for the period, on: the release, any rejected input (an axis value outside its
//     range, a malformed record, the kernel's SYN_DROPPED), and the end of the input (unplug
//     / ENODEV, end of file, read error, signal).  After a rejection nothing moves until the
//     dead-man is pressed again (released and pressed: a deliberate re-grip).
//   * The last frame of every run is the joystick stop.
// Time is a parameter (microseconds on any monotonic clock): the replay of a file runs on the
// records' own time stamps, so the frames of a recorded stream are a pure function of it.
#include <linux/input.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "firmware/apps/erm_host_protocol.hpp"

namespace ermjoy {

enum JoyAxis : uint8_t { kAlpha = 0, kBeta = 1, kRho = 2, kJoyAxes = 3 };
const char* JoyAxisName(int axis);  // "alpha", "beta", "rho"

// One rate's axis.  Its raw value v in [min, max] becomes x = (v - c) / h with c, h the centre
// and half width of the range; |x| <= dead_zone gives 0, outside it the rest of the travel is
// rescaled to (0, 1] so the rate starts from 0 at the zone's edge (no jump); then times sign
// and scale, and UnitToJoy.
struct AxisMap {
  bool mapped = false;
  uint16_t code = 0;          // EV_ABS code (ABS_X ...)
  int sign = 1;               // +1 or -1: + is left / up / in (erm::ErmCommand)
  double scale = 1.0;         // (0, 1]: the fraction of the controller's full rate at full travel
  int32_t min = -32768;       // raw range
  int32_t max = 32767;
  bool range_given = false;   // min/max from the map; else a real device's absinfo replaces them
  double dead_zone = 0.1;     // [0, 0.5], a fraction of the half range
};

struct JoystickMap {
  AxisMap axis[kJoyAxes];
  uint16_t deadman = BTN_TR;  // EV_KEY code
  // A gamepad's left stick to alpha (right = -alpha) and beta (pushed = up; evdev's y grows
  // downwards), its right stick's y to rho (pushed = in), the right shoulder button held.
  static JoystickMap Default();
};

// Limits of the map's values (refused outside them, exit 2).
constexpr double kMaxDeadZone = 0.5;

// Map errors name what is wrong ("alpha.axis: unknown axis ABS_Q" ...).
struct MapError {
  std::string message;
};
// The map file (JSON, strict: unknown or duplicate keys, non-numbers, out-of-range values
// refused):
//   {"deadman": "BTN_TR",
//    "alpha": {"axis": "ABS_X", "sign": -1, "scale": 1.0, "dead_zone": 0.1, "min": -32768, "max": 32767},
//    "beta": {...}, "rho": {...}}
// Every key optional; an axis left out of the file is not mapped (its rate stays 0); at least
// one axis must be.  `axis` is an evdev name or a number 0..ABS_MAX.
bool ReadMapFile(const std::string& path, JoystickMap* map, MapError* err);
bool ParseMapText(const std::string& text, JoystickMap* map, MapError* err);
// "[-]NAME" or "none" (the command line's --alpha/--beta/--rho): code and sign of one axis.
bool ParseAxisSpec(const std::string& spec, AxisMap* a, MapError* err);
// An EV_KEY name or number: the dead-man.
bool ParseButton(const std::string& name, uint16_t* code, MapError* err);
// The whole map's consistency: at least one axis, no axis code twice, values in range.
bool CheckMap(const JoystickMap& map, MapError* err);

// A rate's deflection in [-1, 1] from the raw value (the AxisMap formula above); the value
// must be in [min, max].
double AxisDeflection(const AxisMap& a, int32_t raw);

struct JoyFrame {
  uint64_t t_us = 0;
  erm_master::HostCommand cmd;
};

struct JoystickCounters {
  uint64_t records = 0;         // input records seen
  uint64_t frames = 0;          // frames out (motion and stop)
  uint64_t stops = 0;           // joystick stop frames among them
  uint64_t out_of_range = 0;    // axis values outside [min, max]: rejected
  uint64_t malformed = 0;       // bad records (type beyond EV_MAX, key value not 0/1/2, bad or
                                // backward time stamp): rejected
  uint64_t dropped = 0;         // SYN_DROPPED: the kernel's queue overran, events lost
  uint64_t truncated_bytes = 0; // a partial record at the end of the input
  uint64_t ignored = 0;         // valid records of codes the map does not use
  uint64_t Rejected() const { return out_of_range + malformed + dropped + (truncated_bytes > 0 ? 1 : 0); }
};

enum class JoyEnd : uint8_t { kNone = 0, kEndOfFile, kDeviceGone, kReadError, kTruncated, kSignal };
const char* JoyEndName(JoyEnd e);

class JoystickMapper {
 public:
  explicit JoystickMapper(const JoystickMap& map, uint32_t period_us = erm_master::kJoystickRepeatUs);

  // The next time a frame is due (a held dead-man's repeat), or UINT64_MAX.
  uint64_t NextDue() const { return next_due_; }
  // At most one frame: the repeat due at or before now.  Late by a period or more (a stalled
  // process) it goes out at now and the period restarts from there, never a burst.
  void Advance(uint64_t now_us, std::vector<JoyFrame>* out);
  // One record at now_us.  Call Advance until NextDue() > now_us first (Feed does both).
  void Event(const input_event& ev, uint64_t now_us, std::vector<JoyFrame>* out);
  // Due repeats up to now_us, then the record.
  void Feed(const input_event& ev, uint64_t now_us, std::vector<JoyFrame>* out);
  // A rejection found outside the records (a truncated tail): counted by the caller; stops.
  void Reject(uint64_t now_us, std::vector<JoyFrame>* out);
  // The input is gone: the joystick stop at now, and nothing after it.
  void End(uint64_t now_us, JoyEnd why, std::vector<JoyFrame>* out);

  bool moving() const { return engaged_; }
  bool ended() const { return end_ != JoyEnd::kNone; }
  JoyEnd end() const { return end_; }
  const JoystickMap& map() const { return map_; }
  JoystickCounters& counters() { return counters_; }
  const JoystickCounters& counters() const { return counters_; }

 private:
  bool Held() const { return button_down_ && armed_ && !ended(); }
  void Emit(uint64_t t, bool motion, std::vector<JoyFrame>* out);
  void Disarm(uint64_t now_us, std::vector<JoyFrame>* out);

  JoystickMap map_;
  uint32_t period_us_;
  int32_t value_[kJoyAxes] = {};     // applied raw values
  int32_t pending_[kJoyAxes] = {};   // since the last SYN_REPORT
  bool pending_set_[kJoyAxes] = {};
  bool pending_press_ = false;
  bool dropping_ = false;            // after SYN_DROPPED, until the next SYN_REPORT
  bool button_down_ = false;
  bool armed_ = false;               // pressed since the last rejection
  bool engaged_ = false;             // the last frame out was a motion frame
  bool sent_any_ = false;
  uint64_t last_sent_ = 0;
  uint64_t next_due_ = UINT64_MAX;
  uint8_t seq_ = 0;
  JoyEnd end_ = JoyEnd::kNone;
  JoystickCounters counters_;
};

// Splits a byte stream into records; what is left at the end is a partial record.
class RecordReader {
 public:
  // Appends bytes; complete records go to *out.
  void Push(const uint8_t* data, size_t n, std::vector<input_event>* out);
  size_t leftover() const { return partial_; }

 private:
  uint8_t buf_[sizeof(input_event)] = {};
  size_t partial_ = 0;
};

// A record's own time in microseconds; false if the time stamp is impossible (negative
// seconds, microseconds outside 0..999999).
bool RecordTime(const input_event& ev, uint64_t* us);

struct ReplayResult {
  std::vector<JoyFrame> frames;  // t_us from the first record's time stamp
  JoystickCounters counters;
  JoyEnd end = JoyEnd::kEndOfFile;
};
// The frames a recorded stream of raw records makes, on the records' time stamps (the pure
// function behind `--device FILE`; a record whose time goes backwards is malformed).  The input
// ends at its last record: the joystick stop is sent then.
ReplayResult Replay(const JoystickMap& map, const uint8_t* data, size_t n);
ReplayResult Replay(const JoystickMap& map, const std::vector<input_event>& records);

// A live input: an evdev device through libevdev, or a pipe (FIFO, stdin) of raw records.
class LiveInput {
 public:
  virtual ~LiveInput() = default;
  // Opens `path` (already known not to be a regular file).  For a device: applies its absinfo
  // to the axes without a range of their own, and refuses (false, *err) a device without the
  // map's axes or dead-man button.  grab: EVIOCGRAB, so no other program sees its events.
  static std::unique_ptr<LiveInput> Open(const std::string& path, bool grab, JoystickMap* map, std::string* err);
  virtual int fd() const = 0;
  virtual std::string name() const = 0;
  // Reads what is there (non-blocking) into the mapper at now_us.  False once the input has
  // ended (the mapper has sent its stop; mapper.end() says why).
  virtual bool ReadAvailable(JoystickMapper* m, uint64_t now_us, std::vector<JoyFrame>* out) = 0;
};

}  // namespace ermjoy
