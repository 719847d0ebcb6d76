#include "sim_board/apps/ermctl/joystick_input.hpp"

#include <fcntl.h>
#include <libevdev/libevdev.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "sim_board/scenario/scenario_reader.hpp"

namespace ermjoy {

const char* JoyAxisName(int axis) {
  static const char* const kNames[kJoyAxes] = {"alpha", "beta", "rho"};
  return axis >= 0 && axis < kJoyAxes ? kNames[axis] : "?";
}

const char* JoyEndName(JoyEnd e) {
  switch (e) {
    case JoyEnd::kNone: return "none";
    case JoyEnd::kEndOfFile: return "end_of_file";
    case JoyEnd::kDeviceGone: return "device_gone";
    case JoyEnd::kReadError: return "read_error";
    case JoyEnd::kTruncated: return "truncated_record";
    case JoyEnd::kSignal: return "signal";
  }
  return "?";
}

JoystickMap JoystickMap::Default() {
  JoystickMap m;
  const uint16_t codes[kJoyAxes] = {ABS_X, ABS_Y, ABS_RY};
  for (int i = 0; i < kJoyAxes; ++i) {
    m.axis[i].mapped = true;
    m.axis[i].code = codes[i];
    m.axis[i].sign = -1;
  }
  m.deadman = BTN_TR;
  return m;
}

// ---- the map --------------------------------------------------------------------------------

namespace {

bool CodeFromName(unsigned type, unsigned max, const std::string& name, uint16_t* code) {
  if (name.empty()) return false;
  if (name[0] >= '0' && name[0] <= '9') {
    char* end = nullptr;
    errno = 0;
    const unsigned long v = std::strtoul(name.c_str(), &end, 0);
    if (*end != '\0' || errno != 0 || v > max) return false;
    *code = static_cast<uint16_t>(v);
    return true;
  }
  const int c = libevdev_event_code_from_name(type, name.c_str());
  if (c < 0 || static_cast<unsigned>(c) > max) return false;
  *code = static_cast<uint16_t>(c);
  return true;
}

std::string CodeName(unsigned type, uint16_t code) {
  const char* n = libevdev_event_code_get_name(type, code);
  return n != nullptr ? n : std::to_string(code);
}

void ReadAxis(const scenario::Value& v, AxisMap* a) {
  v.Keys({"axis", "sign", "scale", "dead_zone", "min", "max"});
  const scenario::Value axis = v["axis"];
  if (axis.json().is_string()) {
    if (!CodeFromName(EV_ABS, ABS_MAX, axis.String(), &a->code)) axis.Fail("unknown axis " + axis.String());
  } else {
    a->code = static_cast<uint16_t>(axis.Integer(0, ABS_MAX));
  }
  a->mapped = true;
  if (v.Has("sign")) {
    const scenario::Value s = v["sign"];
    const int64_t sign = s.Integer(-1, 1);
    if (sign == 0) s.Fail("must be 1 or -1");
    a->sign = static_cast<int>(sign);
  }
  if (v.Has("scale")) {
    const scenario::Value s = v["scale"];
    a->scale = s.Number(0.0, 1.0);
    if (a->scale <= 0.0) s.Fail("must be > 0 (0 < scale <= 1)");
  }
  a->dead_zone = v.Number("dead_zone", 0.0, kMaxDeadZone, a->dead_zone);
  if (v.Has("min") != v.Has("max")) v.Fail("give min and max together");
  if (v.Has("min")) {
    a->min = static_cast<int32_t>(v["min"].Integer(INT32_MIN, INT32_MAX));
    a->max = static_cast<int32_t>(v["max"].Integer(INT32_MIN, INT32_MAX));
    if (a->min >= a->max) v["max"].Fail("must be above min");
    a->range_given = true;
  }
}

bool ReadMap(const nlohmann::json& doc, JoystickMap* map, MapError* err) {
  JoystickMap m;  // what the file does not map stays unmapped
  const scenario::Value root(doc);
  root.Keys({"deadman", "alpha", "beta", "rho"});
  for (int i = 0; i < kJoyAxes; ++i) {
    if (root.Has(JoyAxisName(i))) ReadAxis(root[JoyAxisName(i)], &m.axis[i]);
  }
  if (root.Has("deadman")) {
    const scenario::Value d = root["deadman"];
    if (!ParseButton(d.String(), &m.deadman, err)) d.Fail(err->message);
  }
  if (!CheckMap(m, err)) return false;
  *map = m;
  return true;
}

}  // namespace

bool ParseMapText(const std::string& text, JoystickMap* map, MapError* err) {
  try {
    return ReadMap(scenario::ParseText(text), map, err);
  } catch (const scenario::Error& e) {
    err->message = e.message;
    return false;
  }
}

bool ReadMapFile(const std::string& path, JoystickMap* map, MapError* err) {
  try {
    if (ReadMap(scenario::ReadFile(path), map, err)) return true;
    err->message = path + ": " + err->message;
    return false;
  } catch (const scenario::Error& e) {
    err->message = path + ": " + e.message;
    return false;
  }
}

bool ParseAxisSpec(const std::string& spec, AxisMap* a, MapError* err) {
  if (spec == "none") {
    a->mapped = false;
    return true;
  }
  const bool negative = !spec.empty() && spec[0] == '-';
  const std::string name = negative ? spec.substr(1) : spec;
  uint16_t code = 0;
  if (!CodeFromName(EV_ABS, ABS_MAX, name, &code)) {
    err->message = "unknown axis " + spec + " (an evdev name such as ABS_X or ABS_RY, '-' before it to reverse, or none)";
    return false;
  }
  a->mapped = true;
  a->code = code;
  a->sign = negative ? -1 : 1;
  return true;
}

bool ParseButton(const std::string& name, uint16_t* code, MapError* err) {
  if (!CodeFromName(EV_KEY, KEY_MAX, name, code)) {
    err->message = "unknown button " + name + " (an evdev key name such as BTN_TR or BTN_TRIGGER)";
    return false;
  }
  return true;
}

bool CheckMap(const JoystickMap& map, MapError* err) {
  err->message.clear();
  int mapped = 0;
  for (int i = 0; i < kJoyAxes; ++i) {
    const AxisMap& a = map.axis[i];
    if (!a.mapped) continue;
    ++mapped;
    const std::string n = JoyAxisName(i);
    if (a.code > ABS_MAX) err->message = n + ": axis code beyond ABS_MAX";
    else if (a.sign != 1 && a.sign != -1) err->message = n + ": sign must be 1 or -1";
    else if (!(a.scale > 0.0 && a.scale <= 1.0)) err->message = n + ": scale must be in (0, 1]";
    else if (!(a.dead_zone >= 0.0 && a.dead_zone <= kMaxDeadZone)) err->message = n + ": dead zone must be in [0, 0.5]";
    else if (a.min >= a.max) err->message = n + ": min must be below max";
    if (!err->message.empty()) return false;
    for (int k = 0; k < i; ++k) {
      if (map.axis[k].mapped && map.axis[k].code == a.code) {
        err->message = n + " and " + JoyAxisName(k) + " both use " + CodeName(EV_ABS, a.code);
        return false;
      }
    }
  }
  if (mapped == 0) {
    err->message = "no axis mapped (map alpha, beta or rho)";
    return false;
  }
  return true;
}

double AxisDeflection(const AxisMap& a, int32_t raw) {
  const double centre = 0.5 * (static_cast<double>(a.min) + static_cast<double>(a.max));
  const double half = 0.5 * (static_cast<double>(a.max) - static_cast<double>(a.min));
  const double x = std::clamp((static_cast<double>(raw) - centre) / half, -1.0, 1.0);
  const double m = std::fabs(x);
  if (m <= a.dead_zone) return 0.0;
  // The travel past the zone rescaled to (0, 1]: continuous at the zone's edge.
  const double u = (m - a.dead_zone) / (1.0 - a.dead_zone);
  return a.sign * a.scale * std::copysign(u, x);
}

// ---- the mapper -----------------------------------------------------------------------------

JoystickMapper::JoystickMapper(const JoystickMap& map, uint32_t period_us) : map_(map), period_us_(period_us) {
  for (int i = 0; i < kJoyAxes; ++i) {
    const AxisMap& a = map_.axis[i];
    value_[i] = static_cast<int32_t>((static_cast<int64_t>(a.min) + a.max) / 2);  // centred until told
  }
}

void JoystickMapper::Emit(uint64_t t, bool motion, std::vector<JoyFrame>* out) {
  seq_ = static_cast<uint8_t>(seq_ == 255 ? 1 : seq_ + 1);  // 1..255: 0 is "none yet" in TPDO2
  JoyFrame f;
  f.t_us = t;
  if (motion) {
    float d[kJoyAxes] = {0.0F, 0.0F, 0.0F};
    for (int i = 0; i < kJoyAxes; ++i) {
      if (map_.axis[i].mapped) d[i] = static_cast<float>(AxisDeflection(map_.axis[i], value_[i]));
    }
    f.cmd = erm_master::HostCommand::JoystickUnit(seq_, d[kAlpha], d[kBeta], d[kRho], true);
  } else {
    f.cmd = erm_master::HostCommand::JoystickStop(seq_);
    ++counters_.stops;
  }
  out->push_back(f);
  ++counters_.frames;
  last_sent_ = t;
  sent_any_ = true;
  engaged_ = motion;
}

void JoystickMapper::Advance(uint64_t now_us, std::vector<JoyFrame>* out) {
  if (!Held() || next_due_ > now_us) return;
  const uint64_t t = now_us - next_due_ >= period_us_ ? now_us : next_due_;
  Emit(t, true, out);
  next_due_ = t + period_us_;
}

void JoystickMapper::Disarm(uint64_t now_us, std::vector<JoyFrame>* out) {
  armed_ = false;
  pending_press_ = false;
  next_due_ = UINT64_MAX;
  if (engaged_) Emit(now_us, false, out);
}

void JoystickMapper::Reject(uint64_t now_us, std::vector<JoyFrame>* out) {
  if (!ended()) Disarm(now_us, out);
}

void JoystickMapper::Event(const input_event& ev, uint64_t now_us, std::vector<JoyFrame>* out) {
  if (ended()) return;
  ++counters_.records;
  if (ev.type > EV_MAX) {
    ++counters_.malformed;
    Disarm(now_us, out);
    return;
  }
  if (dropping_) {  // evdev: after SYN_DROPPED, everything up to the next SYN_REPORT is stale
    if (ev.type == EV_SYN && ev.code == SYN_REPORT) dropping_ = false;
    ++counters_.ignored;
    return;
  }
  switch (ev.type) {
    case EV_SYN:
      if (ev.code == SYN_REPORT) {
        for (int i = 0; i < kJoyAxes; ++i) {
          if (pending_set_[i]) value_[i] = pending_[i];
          pending_set_[i] = false;
        }
        if (pending_press_) {
          pending_press_ = false;
          button_down_ = true;
          armed_ = true;
          if (!engaged_ && next_due_ == UINT64_MAX) {
            next_due_ = sent_any_ ? std::max(now_us, last_sent_ + period_us_) : now_us;
          }
        }
        Advance(now_us, out);
      } else if (ev.code == SYN_DROPPED) {
        ++counters_.dropped;
        Disarm(now_us, out);
        dropping_ = true;
      } else {
        ++counters_.ignored;
      }
      return;
    case EV_KEY:
      if (ev.code != map_.deadman) break;
      if (ev.value == 0) {  // released: the stop now, not at the SYN_REPORT
        button_down_ = false;
        pending_press_ = false;
        next_due_ = UINT64_MAX;
        if (engaged_) Emit(now_us, false, out);
      } else if (ev.value == 1) {
        pending_press_ = true;
      } else if (ev.value != 2) {  // 2 is the kernel's auto-repeat of a held key
        ++counters_.malformed;
        Disarm(now_us, out);
      }
      return;
    case EV_ABS:
      for (int i = 0; i < kJoyAxes; ++i) {
        const AxisMap& a = map_.axis[i];
        if (!a.mapped || a.code != ev.code) continue;
        if (ev.value < a.min || ev.value > a.max) {
          ++counters_.out_of_range;
          Disarm(now_us, out);
        } else {
          pending_[i] = ev.value;
          pending_set_[i] = true;
        }
        return;
      }
      break;
    default:
      break;
  }
  ++counters_.ignored;
}

void JoystickMapper::Feed(const input_event& ev, uint64_t now_us, std::vector<JoyFrame>* out) {
  while (next_due_ <= now_us && Held()) Advance(next_due_, out);
  Event(ev, now_us, out);
}

void JoystickMapper::End(uint64_t now_us, JoyEnd why, std::vector<JoyFrame>* out) {
  if (ended()) return;
  Emit(now_us, false, out);
  end_ = why;
  next_due_ = UINT64_MAX;
}

// ---- records and replay ----------------------------------------------------------------------

void RecordReader::Push(const uint8_t* data, size_t n, std::vector<input_event>* out) {
  while (n > 0) {
    const size_t take = std::min(n, sizeof(input_event) - partial_);
    std::memcpy(buf_ + partial_, data, take);
    partial_ += take;
    data += take;
    n -= take;
    if (partial_ == sizeof(input_event)) {
      input_event ev;
      std::memcpy(&ev, buf_, sizeof ev);
      out->push_back(ev);
      partial_ = 0;
    }
  }
}

bool RecordTime(const input_event& ev, uint64_t* us) {
  const long long sec = static_cast<long long>(ev.input_event_sec);
  const long long usec = static_cast<long long>(ev.input_event_usec);
  if (sec < 0 || sec > 1000000000000LL || usec < 0 || usec >= 1000000) return false;
  *us = static_cast<uint64_t>(sec) * 1000000u + static_cast<uint64_t>(usec);
  return true;
}

namespace {
ReplayResult ReplayRecords(const JoystickMap& map, const std::vector<input_event>& records, size_t truncated) {
  ReplayResult r;
  JoystickMapper m(map);
  bool have_t0 = false;
  uint64_t t0 = 0, last = 0;
  for (const input_event& ev : records) {
    uint64_t t = 0;
    if (!RecordTime(ev, &t) || (have_t0 && (t < t0 || t - t0 < last))) {
      ++m.counters().records;
      ++m.counters().malformed;
      m.Reject(last, &r.frames);
      continue;
    }
    if (!have_t0) {
      t0 = t;
      have_t0 = true;
    }
    last = t - t0;
    m.Feed(ev, last, &r.frames);
  }
  if (truncated > 0) m.counters().truncated_bytes = truncated;
  m.End(last, truncated > 0 ? JoyEnd::kTruncated : JoyEnd::kEndOfFile, &r.frames);
  r.counters = m.counters();
  r.end = m.end();
  return r;
}
}  // namespace

ReplayResult Replay(const JoystickMap& map, const std::vector<input_event>& records) {
  return ReplayRecords(map, records, 0);
}

ReplayResult Replay(const JoystickMap& map, const uint8_t* data, size_t n) {
  RecordReader reader;
  std::vector<input_event> records;
  reader.Push(data, n, &records);
  return ReplayRecords(map, records, reader.leftover());
}

// ---- live inputs ------------------------------------------------------------------------------

namespace {

class PipeInput final : public LiveInput {
 public:
  PipeInput(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}
  ~PipeInput() override { close(fd_); }
  int fd() const override { return fd_; }
  std::string name() const override { return name_; }

  bool ReadAvailable(JoystickMapper* m, uint64_t now_us, std::vector<JoyFrame>* out) override {
    m->Advance(now_us, out);
    uint8_t buf[64 * sizeof(input_event)];
    for (;;) {
      const ssize_t n = read(fd_, buf, sizeof buf);
      if (n > 0) {
        records_.clear();
        reader_.Push(buf, static_cast<size_t>(n), &records_);
        for (const input_event& ev : records_) {
          uint64_t t = 0;
          if (!RecordTime(ev, &t)) {  // the pipe's clock is ours, but a bad stamp is a bad record
            ++m->counters().records;
            ++m->counters().malformed;
            m->Reject(now_us, out);
            continue;
          }
          m->Event(ev, now_us, out);
        }
        continue;
      }
      if (n == 0) {
        m->counters().truncated_bytes = reader_.leftover();
        m->End(now_us, reader_.leftover() > 0 ? JoyEnd::kTruncated : JoyEnd::kEndOfFile, out);
        return false;
      }
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return true;
      m->End(now_us, errno == ENODEV ? JoyEnd::kDeviceGone : JoyEnd::kReadError, out);
      return false;
    }
  }

 private:
  int fd_;
  std::string name_;
  RecordReader reader_;
  std::vector<input_event> records_;
};

class EvdevInput final : public LiveInput {
 public:
  EvdevInput(int fd, libevdev* dev) : fd_(fd), dev_(dev) {}
  ~EvdevInput() override {
    libevdev_free(dev_);
    close(fd_);
  }
  int fd() const override { return fd_; }
  std::string name() const override {
    const char* n = libevdev_get_name(dev_);
    return n != nullptr ? n : "";
  }

  bool ReadAvailable(JoystickMapper* m, uint64_t now_us, std::vector<JoyFrame>* out) override {
    m->Advance(now_us, out);
    for (;;) {
      input_event ev;
      int rc = libevdev_next_event(dev_, LIBEVDEV_READ_FLAG_NORMAL, &ev);
      if (rc == LIBEVDEV_READ_STATUS_SUCCESS) {
        m->Event(ev, now_us, out);
        continue;
      }
      if (rc == LIBEVDEV_READ_STATUS_SYNC) {
        // ev is the SYN_DROPPED: the mapper stops and discards up to the SYN_REPORT that ends
        // libevdev's resynchronisation; the axes are then set from libevdev's view of the
        // device, and the dead-man must be pressed again.
        m->Event(ev, now_us, out);
        while ((rc = libevdev_next_event(dev_, LIBEVDEV_READ_FLAG_SYNC, &ev)) == LIBEVDEV_READ_STATUS_SYNC) {
          m->Event(ev, now_us, out);
        }
        for (int i = 0; i < kJoyAxes; ++i) {
          const AxisMap& a = m->map().axis[i];
          if (!a.mapped) continue;
          input_event axis{};
          axis.type = EV_ABS;
          axis.code = a.code;
          axis.value = libevdev_get_event_value(dev_, EV_ABS, a.code);
          m->Event(axis, now_us, out);
        }
        input_event report{};
        report.type = EV_SYN;
        report.code = SYN_REPORT;
        m->Event(report, now_us, out);
      }
      if (rc == -EAGAIN) return true;
      if (rc < 0 && rc != -EINTR) {
        m->End(now_us, rc == -ENODEV ? JoyEnd::kDeviceGone : JoyEnd::kReadError, out);
        return false;
      }
    }
  }

 private:
  int fd_;
  libevdev* dev_;
};

}  // namespace

std::unique_ptr<LiveInput> LiveInput::Open(const std::string& path, bool grab, JoystickMap* map, std::string* err) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    *err = path + ": " + std::strerror(errno);
    return nullptr;
  }
  if (S_ISFIFO(st.st_mode) || S_ISSOCK(st.st_mode)) {
    // Blocking open: a FIFO's reader waits for its writer (non-blocking, it would read EOF).
    const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 || fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK) != 0) {
      *err = path + ": " + std::strerror(errno);
      if (fd >= 0) close(fd);
      return nullptr;
    }
    return std::make_unique<PipeInput>(fd, path);
  }
  if (!S_ISCHR(st.st_mode)) {
    *err = path + ": not an input device, FIFO or regular file";
    return nullptr;
  }
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    *err = path + ": " + std::strerror(errno) + (errno == EACCES ? " (add yourself to the input group)" : "");
    return nullptr;
  }
  libevdev* dev = nullptr;
  const int rc = libevdev_new_from_fd(fd, &dev);
  if (rc < 0) {
    *err = path + ": not an evdev device (" + std::strerror(-rc) + ")";
    close(fd);
    return nullptr;
  }
  auto in = std::make_unique<EvdevInput>(fd, dev);
  const std::string name = in->name();
  for (int i = 0; i < kJoyAxes; ++i) {
    AxisMap& a = map->axis[i];
    if (!a.mapped) continue;
    const input_absinfo* info = libevdev_get_abs_info(dev, a.code);
    if (info == nullptr) {
      *err = path + " (" + name + ") has no axis " + CodeName(EV_ABS, a.code) + " for " + JoyAxisName(i) +
             " (see --map, --" + JoyAxisName(i) + ")";
      return nullptr;
    }
    if (!a.range_given) {
      a.min = info->minimum;
      a.max = info->maximum;
    }
    if (a.min >= a.max) {
      *err = path + ": axis " + CodeName(EV_ABS, a.code) + " reports an empty range; give min and max in the map";
      return nullptr;
    }
  }
  if (!libevdev_has_event_code(dev, EV_KEY, map->deadman)) {
    *err = path + " (" + name + ") has no button " + CodeName(EV_KEY, map->deadman) + " for the dead-man (see --deadman-button)";
    return nullptr;
  }
  if (grab && libevdev_grab(dev, LIBEVDEV_GRAB) < 0) {
    *err = path + ": cannot grab the device (another program has it)";
    return nullptr;
  }
  return in;
}

}  // namespace ermjoy
