// ermctl --bus IFACE COMMAND [ARGS...]: a command-line client for the ERM's CAN bus, usable
// next to candump/cansend.  Each command is one row of kCommands (name, usage, function):
// adding one is adding a function and a row.  Output: one JSON object per line.
//
//   monitor --duration S|--forever [--raw]  decode and print every frame (NMT, SYNC, EMCY,
//                                      heartbeat, drive TPDO1, wrist TPDO, SDO)
//   nmt start|stop|preop|reset|resetcomm NODE|all
//   sdo read NODE INDEX SUB [--real32] expedited upload, e.g. sdo read 3 0x6041 0
//   sdo write NODE INDEX SUB VALUE SIZE   expedited download of SIZE (1, 2, 4) bytes
//   sync --hz F --count N|--duration S|--forever   SYNC producer (stands in for the master)
//   busload [--duration S] [--bitrate B]     measured load: worst-case stuffed bits of
//                                            the frames seen, over the capacity
//   busload --computed [--sync-hz F] [--bitrate B]   worst case of the ERM bus (PDO map,
//                                            telemetry, heartbeats: sim_board/can/erm_bus_load.hpp)
//   joystick --device /dev/input/eventN|FILE|FIFO [--map F] [--alpha|--beta|--rho [-]AXIS]
//            [--deadman-button BTN] [--dead-zone F] [--dry-run] [--grab]
//                                      an evdev stick with a dead-man to joystick frames at the
//                                      protocol's rate (sim_board/apps/ermctl/joystick_input.hpp)
//   voice WORD | joystick A B R [--deadman] [--duration S] | target ALPHA_DEG BETA_DEG RHO_MM
//   | save N | recall N | stop | reset | enable | disable
//                                      host commands to the ERM master (0x201, layout in
//                                      firmware/apps/erm_host_protocol.hpp); each waits for
//                                      the master's acknowledgement in TPDO2 (exit 1 refused)
//   telemetry --count N|--duration S|--forever   decoded master telemetry (0x181 pose, 0x281 status)
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/stat.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "firmware/apps/erm_host_protocol.hpp"
#include "firmware/apps/erm_master.hpp"
#include "firmware/canopen/canopen.hpp"
#include "firmware/canopen/cia402.hpp"
#include "firmware/canopen/emcy.hpp"
#include "firmware/canopen/nmt.hpp"
#include "firmware/canopen/pdo.hpp"
#include "firmware/canopen/sdo_server.hpp"
#include "firmware/canopen/sync.hpp"
#include "firmware/erm/erm_refusal.hpp"
#include "sim_board/apps/cli/cli.hpp"
#include "sim_board/apps/ermctl/joystick_input.hpp"
#include "sim_board/can/can_bits.hpp"
#include "sim_board/can/erm_bus_load.hpp"
#include "sim_board/can/erm_frame_json.hpp"
#include "sim_board/can/socket_can_port.hpp"

namespace {

using nlohmann::json;

constexpr uint8_t kMasterNode = sim::kErmFrameMasterNode;

// The bus is opened on a command's first use of it, after the command has checked its
// arguments: a typo exits 2 with its message, with or without CAN.
struct Ctx {
  std::string bus;
  std::vector<std::string> args;  // after the command name
  sim::SocketCanPort socket;
  bool open = false;
  sim::SocketCanPort* Port() {
    if (!open) {
      std::string err;
      if (!socket.Open(bus.c_str(), &err)) {
        std::fprintf(stderr, "ermctl: %s\n", err.c_str());
        std::exit(1);
      }
      open = true;
    }
    return &socket;
  }
};

int Usage(const std::string& msg) {
  std::fprintf(stderr, "ermctl: %s (ermctl --help)\n", msg.c_str());
  return 2;
}

void Print(const json& j) {
  std::printf("%s\n", j.dump().c_str());
  std::fflush(stdout);
}

bool ParseNum(const std::string& s, long long* out) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 0);
  if (end == s.c_str() || *end != '\0' || errno != 0) return false;
  *out = v;
  return true;
}
bool ParseDouble(const std::string& s, double* out) {
  char* end = nullptr;
  errno = 0;
  *out = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && errno != ERANGE && std::isfinite(*out);
}
// A time span: (0, kMaxSeconds].  Commands that would otherwise run until interrupted take
// --duration S (or --count N), or --forever to say so.
constexpr double kMaxSeconds = 1e6;
bool ParseSeconds(const std::string& s, double* out) { return ParseDouble(s, out) && *out > 0.0 && *out <= kMaxSeconds; }
bool ParseNode(const std::string& s, uint8_t* node, bool allow_all) {
  if (allow_all && s == "all") {
    *node = 0;
    return true;
  }
  long long v = 0;
  if (!ParseNum(s, &v) || v < 1 || v > 127) return false;
  *node = static_cast<uint8_t>(v);
  return true;
}
// "--name value" option among args; false if absent.
bool Option(const std::vector<std::string>& a, const char* name, std::string* value) {
  for (size_t i = 0; i + 1 < a.size(); ++i) {
    if (a[i] == name) {
      *value = a[i + 1];
      return true;
    }
  }
  return false;
}
bool Flag(const std::vector<std::string>& a, const char* name) {
  for (const auto& s : a) {
    if (s == name) return true;
  }
  return false;
}

// The end of a run: duration given, else --forever (or a count) was required.
bool RunLength(const std::vector<std::string>& a, bool count_allowed, bool count_given, double* duration,
               std::string* why) {
  std::string v;
  if (Option(a, "--duration", &v)) {
    if (!ParseSeconds(v, duration)) {
      *why = "bad --duration " + v + " (0 < S <= 1e6 s)";
      return false;
    }
    return true;
  }
  *duration = 0.0;
  if (!count_given && !Flag(a, "--forever")) {
    *why = std::string("give --duration S") + (count_allowed ? ", --count N" : "") + " or --forever";
    return false;
  }
  return true;
}
using sim::Hex;
using sim::PoseJson;
using sim::StatusJson;

int CmdMonitor(Ctx& c) {
  double duration = 0.0;
  std::string why;
  if (!RunLength(c.args, false, false, &duration, &why)) return Usage("monitor: " + why);
  const bool raw = Flag(c.args, "--raw");
  const int64_t t0 = sim::MonotonicMicros();
  const int64_t end = duration > 0 ? t0 + static_cast<int64_t>(duration * 1e6) : INT64_MAX;
  hal::CanFrame f;
  while (sim::MonotonicMicros() < end) {
    if (!c.Port()->WaitReadable(std::min<int64_t>(end - sim::MonotonicMicros(), 200000))) continue;
    while (c.Port()->Receive(&f)) {
      json j = sim::DecodeErmFrame(f);
      j["t"] = static_cast<double>(sim::MonotonicMicros() - t0) * 1e-6;
      if (raw) {
        std::string d;
        for (int i = 0; i < f.dlc; ++i) d += Hex(f.data[i], 2).substr(2);
        j["data"] = d;
      }
      Print(j);
    }
  }
  return 0;
}

// ---- NMT, SDO, SYNC -------------------------------------------------------------------------

int CmdNmt(Ctx& c) {
  if (c.args.size() != 2) return Usage("nmt start|stop|preop|reset|resetcomm NODE|all");
  static const struct {
    const char* name;
    canopen::NmtCommand cmd;
  } kNmt[] = {{"start", canopen::NmtCommand::kStart},
              {"stop", canopen::NmtCommand::kStop},
              {"preop", canopen::NmtCommand::kEnterPreOperational},
              {"reset", canopen::NmtCommand::kResetNode},
              {"resetcomm", canopen::NmtCommand::kResetCommunication}};
  uint8_t node = 0;
  if (!ParseNode(c.args[1], &node, true)) return Usage("bad node " + c.args[1]);
  for (const auto& n : kNmt) {
    if (c.args[0] == n.name) {
      const bool ok = c.Port()->Send(canopen::EncodeNmt(n.cmd, node));
      Print({{"nmt", n.name}, {"node", node}, {"sent", ok}});
      return ok ? 0 : 1;
    }
  }
  return Usage("unknown NMT command " + c.args[0]);
}

int CmdSdo(Ctx& c) {
  const auto& a = c.args;
  if (a.size() < 4) return Usage("sdo read NODE INDEX SUB | sdo write NODE INDEX SUB VALUE SIZE");
  uint8_t node = 0;
  long long index = 0, sub = 0;
  if (!ParseNode(a[1], &node, false) || !ParseNum(a[2], &index) || index < 0 || index > 0xFFFF ||
      !ParseNum(a[3], &sub) || sub < 0 || sub > 0xFF) {
    return Usage("bad NODE INDEX SUB");
  }
  hal::CanFrame req;
  if (a[0] == "read" && (a.size() == 4 || (a.size() == 5 && a[4] == "--real32"))) {
    req = canopen::SdoUploadRequest(node, static_cast<uint16_t>(index), static_cast<uint8_t>(sub));
  } else if (a[0] == "write" && a.size() == 6) {
    long long value = 0, size = 0;
    if (!ParseNum(a[4], &value) || !ParseNum(a[5], &size) || (size != 1 && size != 2 && size != 4)) {
      return Usage("bad VALUE or SIZE (1, 2 or 4)");
    }
    req = canopen::SdoDownloadRequest(node, static_cast<uint16_t>(index), static_cast<uint8_t>(sub),
                                      static_cast<uint32_t>(value), static_cast<int>(size));
  } else {
    return Usage("sdo read NODE INDEX SUB | sdo write NODE INDEX SUB VALUE SIZE");
  }
  const sim::CanFilter reply_filter{static_cast<uint16_t>(canopen::kCobSdoTxBase + node), 0x7FF};
  c.Port()->SetFilters(&reply_filter, 1);
  if (!c.Port()->Send(req)) return Usage("send failed");
  hal::CanFrame f;
  const int64_t deadline = sim::MonotonicMicros() + 1000000;
  while (sim::MonotonicMicros() < deadline) {
    if (!c.Port()->ReceiveWait(&f, deadline - sim::MonotonicMicros())) break;
    const canopen::SdoReply r = canopen::ParseSdoReply(f, node);
    if (r.kind == canopen::SdoReply::kInvalid || r.index != index || r.sub != sub) continue;
    json j{{"node", node}, {"index", Hex(static_cast<uint32_t>(index), 4)}, {"sub", sub}};
    if (r.kind == canopen::SdoReply::kAbort) {
      j["abort"] = Hex(r.value, 8);
      Print(j);
      return 1;
    }
    if (r.kind == canopen::SdoReply::kUploadOk) {
      j["value"] = r.value;
      j["hex"] = Hex(r.value, 2 * (r.size > 0 ? r.size : 4));
      if (Flag(a, "--real32")) {  // the object is a REAL32 (e.g. 0x2000 gains)
        float fv = 0.0F;
        std::memcpy(&fv, &r.value, sizeof fv);
        j["real32"] = static_cast<double>(fv);
      }
    } else {
      j["written"] = true;
    }
    Print(j);
    return 0;
  }
  Print({{"node", node}, {"error", "no SDO reply within 1 s"}});
  return 1;
}

int CmdSync(Ctx& c) {
  std::string v;
  double hz = 0.0, duration = 0.0;
  long long count = 0;
  if (!Option(c.args, "--hz", &v) || !ParseDouble(v, &hz) || hz <= 0.0 || hz > 10000.0) {
    return Usage("sync --hz F (0 < F <= 10000) [--count N | --duration S]");
  }
  const bool has_count = Option(c.args, "--count", &v);
  if (has_count && (!ParseNum(v, &count) || count < 1 || count > 1000000000LL)) return Usage("bad --count (1..1e9)");
  std::string why;
  if (!RunLength(c.args, true, has_count, &duration, &why)) return Usage("sync: " + why);
  const auto period_ns = static_cast<int64_t>(1e9 / hz);
  // A SYNC producer must be punctual: real-time priority where permitted (root, UML).
  sched_param sp{};
  sp.sched_priority = 50;
  sched_setscheduler(0, SCHED_FIFO, &sp);
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const int64_t t_end = duration > 0 ? sim::MonotonicMicros() + static_cast<int64_t>(duration * 1e6) : INT64_MAX;
  long long sent = 0, failed = 0;
  while ((count == 0 || sent + failed < count) && sim::MonotonicMicros() < t_end) {
    if (c.Port()->Send(canopen::MakeFrame(canopen::kCobSync, 0))) {
      ++sent;
    } else {
      ++failed;
    }
    hal::CanFrame sink;
    while (c.Port()->Receive(&sink)) {
    }
    const int64_t ns = next.tv_nsec + period_ns;
    next.tv_sec += static_cast<time_t>(ns / 1000000000);
    next.tv_nsec = static_cast<long>(ns % 1000000000);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  Print({{"syncs_sent", sent}, {"send_failed", failed}, {"hz", hz}});
  return failed == 0 ? 0 : 1;
}

// ---- bus load ---------------------------------------------------------------------------------

int CmdBusload(Ctx& c) {
  std::string v;
  double bitrate = 1e6, sync_hz = 500.0, duration = 1.0;
  if (Option(c.args, "--bitrate", &v) && (!ParseDouble(v, &bitrate) || bitrate < 10e3 || bitrate > 1e6)) {
    return Usage("bad --bitrate (10000..1000000)");
  }
  if (Flag(c.args, "--computed")) {
    if (Option(c.args, "--sync-hz", &v) && (!ParseDouble(v, &sync_hz) || sync_hz <= 0 || sync_hz > 10000)) {
      return Usage("bad --sync-hz (0 < F <= 10000)");
    }
    // The one model (sim_board/can/erm_bus_load.hpp, as erm_sim's summary) with the master's
    // default telemetry divider and heartbeat period.
    const erm_master::ErmMasterConfig defaults;
    const double heartbeat_hz = 1000.0 / defaults.node_heartbeat_ms;
    uint32_t bits = 0;
    for (uint8_t d : sim::kErmCyclicDlcs) bits += sim::CanFrameBitsWorstCase(d);
    Print({{"computed_worst_case", static_cast<double>(sim::ErmWorstCaseBusLoad(sync_hz, defaults.telemetry_divider,
                                                                               heartbeat_hz,
                                                                               static_cast<uint32_t>(bitrate)))},
           {"sync_hz", sync_hz},
           {"bits_per_sync_period", bits},
           {"bitrate", bitrate}});
    return 0;
  }
  if (Option(c.args, "--duration", &v) && !ParseSeconds(v, &duration)) return Usage("bad --duration (0 < S <= 1e6)");
  uint64_t bits = 0, frames = 0, syncs = 0;
  hal::CanFrame f;
  const int64_t t0 = sim::MonotonicMicros();
  const int64_t end = t0 + static_cast<int64_t>(duration * 1e6);
  while (sim::MonotonicMicros() < end) {
    c.Port()->WaitReadable(end - sim::MonotonicMicros());
    while (c.Port()->Receive(&f)) {
      bits += sim::CanFrameBitsWorstCase(f);
      ++frames;
      if (f.id == canopen::kCobSync) ++syncs;
    }
  }
  const auto elapsed_us = static_cast<uint64_t>(sim::MonotonicMicros() - t0);
  Print({{"measured", static_cast<double>(sim::CanBusLoad(bits, elapsed_us, static_cast<uint32_t>(bitrate)))},
         {"frames", frames},
         {"bits", bits},
         {"sync_hz", static_cast<double>(syncs) / (static_cast<double>(elapsed_us) * 1e-6)},
         {"seconds", static_cast<double>(elapsed_us) * 1e-6},
         {"bitrate", bitrate}});
  return 0;
}

// ---- host commands to the master (firmware/apps/erm_host_protocol.hpp) -------------------------

// Sequence number: --seq N, else from the clock (so consecutive invocations differ).
bool SeqOf(const std::vector<std::string>& a, uint8_t* seq) {
  std::string v;
  long long n = 0;
  if (Option(a, "--seq", &v)) {
    if (!ParseNum(v, &n) || n < 0 || n > 255) return false;
    *seq = static_cast<uint8_t>(n);
    return true;
  }
  *seq = static_cast<uint8_t>((sim::MonotonicMicros() / 1000) & 0xFF);
  return true;
}

// Sends one host command and waits (1 s, unless --no-wait) for the master's TPDO2 to
// acknowledge its sequence number.  Exit 0 accepted, 1 refused / no answer.
int SendHost(Ctx& c, const erm_master::HostCommand& cmd) {
  const bool wait = !Flag(c.args, "--no-wait");
  const sim::CanFilter filter{static_cast<uint16_t>(erm_master::kTelemetryStatusCobBase + kMasterNode), 0x7FF};
  c.Port()->SetFilters(&filter, 1);
  const bool ok = c.Port()->Send(erm_master::EncodeHostCommand(kMasterNode, cmd));
  json j{{"command", static_cast<int>(cmd.type)}, {"seq", cmd.seq}, {"sent", ok}};
  if (!ok || !wait) {
    Print(j);
    return ok ? 0 : 1;
  }
  hal::CanFrame f;
  const int64_t deadline = sim::MonotonicMicros() + 1000000;
  while (sim::MonotonicMicros() < deadline) {
    if (!c.Port()->ReceiveWait(&f, deadline - sim::MonotonicMicros())) break;
    erm_master::TelemetryStatus s;
    if (erm_master::DecodeTelemetryStatus(f, kMasterNode, &s) != erm_master::TelemetryDecode::kOk) continue;
    if (s.last_seq != cmd.seq) continue;
    j["result"] = s.last_result;
    j["result_name"] = erm::ResultName(s.last_result);
    j["status"] = StatusJson(s);
    Print(j);
    return s.last_result == 0 ? 0 : 1;
  }
  j["error"] = "no acknowledgement in the master's telemetry within 1 s";
  Print(j);
  return 1;
}

int CmdVoice(Ctx& c) {
  if (c.args.empty()) return Usage("voice WORD (up|down|left|right|in|out, or arriba|abajo|izquierda|derecha|dentro|fuera)");
  uint8_t seq = 0;
  if (!SeqOf(c.args, &seq)) return Usage("bad --seq (0..255)");
  // Parsed here, on the host; the master takes the word's code.
  const erm::VoiceWord w = erm::ParseVoiceWord(c.args[0].c_str());
  if (w == erm::VoiceWord::kUnknown && !Flag(c.args, "--send-unknown")) return Usage("unknown voice word " + c.args[0]);
  return SendHost(c, erm_master::HostCommand::Voice(seq, w));
}

// ---- joystick --device: an evdev stick (sim_board/apps/ermctl/joystick_input.hpp) -------------

volatile sig_atomic_t g_signal = 0;
void OnSignal(int) { g_signal = 1; }

json JoyFrameJson(const ermjoy::JoyFrame& f, uint64_t t0_us) {
  return {{"t_us", f.t_us - t0_us},
          {"seq", f.cmd.seq},
          {"alpha", f.cmd.joy_alpha},
          {"beta", f.cmd.joy_beta},
          {"rho", f.cmd.joy_rho},
          {"deadman", f.cmd.deadman}};
}

json JoySummary(const ermjoy::JoystickCounters& k, ermjoy::JoyEnd end, uint64_t send_failed) {
  return {{"joystick", "end"},
          {"end", ermjoy::JoyEndName(end)},
          {"records", k.records},
          {"frames", k.frames},
          {"stops", k.stops},
          {"send_failed", send_failed},
          {"ignored", k.ignored},
          {"rejected",
           {{"out_of_range", k.out_of_range},
            {"malformed", k.malformed},
            {"dropped", k.dropped},
            {"truncated_bytes", k.truncated_bytes}}}};
}

// Exit 0 when the input ended as inputs do (end of file, a signal) with nothing refused and every
// frame sent; 1 otherwise (device unplugged, read error, rejected input, send failure).
int JoyStatus(const ermjoy::JoystickCounters& k, ermjoy::JoyEnd end, uint64_t send_failed) {
  const bool normal_end = end == ermjoy::JoyEnd::kEndOfFile || end == ermjoy::JoyEnd::kSignal;
  return normal_end && k.Rejected() == 0 && send_failed == 0 ? 0 : 1;
}

int CmdJoystickDevice(Ctx& c) {
  CLI::App app{"An evdev joystick or gamepad (or a file / FIFO of struct input_event records) to the "
               "master's joystick frames, with a dead-man button.",
               "ermctl joystick"};
  std::string device, map_file, deadman;
  std::string spec[ermjoy::kJoyAxes];
  double dead_zone = -1.0;
  bool dry_run = false, grab = false;
  app.add_option("--device", device, "/dev/input/eventN, or a file or FIFO of raw input_event records")->required();
  app.add_option("--map", map_file, "JSON map file (README: ermctl joystick); default: a gamepad's sticks");
  for (int i = 0; i < ermjoy::kJoyAxes; ++i) {
    app.add_option(std::string("--") + ermjoy::JoyAxisName(i), spec[i], "[-]AXIS (evdev name, e.g. -ABS_Y) or none");
  }
  app.add_option("--deadman-button", deadman, "evdev key name of the dead-man (default BTN_TR)");
  app.add_option("--dead-zone", dead_zone, "dead zone of every axis, fraction of the half range")
      ->check(cli::Number(0.0, ermjoy::kMaxDeadZone));
  app.add_flag("--dry-run", dry_run, "print the frames (JSON lines) instead of sending them; a file is "
                                     "replayed on its own time stamps without waiting");
  app.add_flag("--grab", grab, "grab the device (EVIOCGRAB): no other program sees its events");
  std::vector<std::string> rev(c.args.rbegin(), c.args.rend());
  try {
    app.parse(rev);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  ermjoy::JoystickMap map = ermjoy::JoystickMap::Default();
  ermjoy::MapError err;
  if (!map_file.empty() && !ermjoy::ReadMapFile(map_file, &map, &err)) return Usage("joystick --map: " + err.message);
  for (int i = 0; i < ermjoy::kJoyAxes; ++i) {
    if (!spec[i].empty() && !ermjoy::ParseAxisSpec(spec[i], &map.axis[i], &err)) {
      return Usage(std::string("joystick --") + ermjoy::JoyAxisName(i) + ": " + err.message);
    }
  }
  if (!deadman.empty() && !ermjoy::ParseButton(deadman, &map.deadman, &err)) return Usage("joystick: " + err.message);
  if (dead_zone >= 0.0) {
    for (auto& a : map.axis) a.dead_zone = dead_zone;
  }
  if (!ermjoy::CheckMap(map, &err)) return Usage("joystick: " + err.message);

  struct sigaction sa {};
  sa.sa_handler = OnSignal;  // no SA_RESTART: poll and sleeps return at once
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  uint64_t send_failed = 0;
  auto out = [&](const ermjoy::JoyFrame& f, uint64_t t0) {
    if (dry_run) {
      Print(JoyFrameJson(f, t0));
    } else if (!c.Port()->Send(erm_master::EncodeHostCommand(kMasterNode, f.cmd))) {
      ++send_failed;
    }
  };

  struct stat st {};
  if (stat(device.c_str(), &st) != 0) return Usage("joystick --device " + device + ": " + std::strerror(errno));
  if (S_ISREG(st.st_mode)) {
    // A recording: its frames are a pure function of it (ermjoy::Replay), sent on its time stamps.
    constexpr off_t kMaxReplayBytes = 64 << 20;
    if (st.st_size > kMaxReplayBytes) return Usage("joystick --device " + device + ": larger than 64 MiB");
    std::vector<uint8_t> bytes(static_cast<size_t>(st.st_size));
    FILE* fp = std::fopen(device.c_str(), "rb");
    if (fp == nullptr || std::fread(bytes.data(), 1, bytes.size(), fp) != bytes.size()) {
      if (fp != nullptr) std::fclose(fp);
      return Usage("joystick --device " + device + ": cannot read it");
    }
    std::fclose(fp);
    const ermjoy::ReplayResult r = ermjoy::Replay(map, bytes.data(), bytes.size());
    ermjoy::JoyEnd end = r.end;
    ermjoy::JoystickCounters k = r.counters;
    const int64_t start = sim::MonotonicMicros();
    uint8_t last_seq = 0;
    uint64_t frames_out = 0, stops_out = 0;
    for (const ermjoy::JoyFrame& f : r.frames) {
      while (!dry_run && !g_signal && sim::MonotonicMicros() - start < static_cast<int64_t>(f.t_us)) {
        const int64_t wait = static_cast<int64_t>(f.t_us) - (sim::MonotonicMicros() - start);
        timespec ts{static_cast<time_t>(wait / 1000000), static_cast<long>(wait % 1000000) * 1000};
        nanosleep(&ts, nullptr);
      }
      if (g_signal) {  // interrupted mid-replay: the stop, as for any end of the input
        ermjoy::JoyFrame stop;
        stop.t_us = static_cast<uint64_t>(sim::MonotonicMicros() - start);
        stop.cmd = erm_master::HostCommand::JoystickStop(static_cast<uint8_t>(last_seq == 255 ? 1 : last_seq + 1));
        out(stop, 0);
        end = ermjoy::JoyEnd::kSignal;
        k.frames = frames_out + 1;
        k.stops = stops_out + 1;
        break;
      }
      out(f, 0);
      last_seq = f.cmd.seq;
      ++frames_out;
      if (f.cmd.deadman == 0) ++stops_out;
    }
    Print(JoySummary(k, end, send_failed));
    return JoyStatus(k, end, send_failed);
  }

  std::string why;
  std::unique_ptr<ermjoy::LiveInput> in = ermjoy::LiveInput::Open(device, grab, &map, &why);
  if (!in) return g_signal ? 1 : Usage("joystick --device " + why);
  if (!dry_run) c.Port();  // the bus before the first event, so a missing bus is found at once
  ermjoy::JoystickMapper m(map);
  const auto t0 = static_cast<uint64_t>(sim::MonotonicMicros());
  std::vector<ermjoy::JoyFrame> frames;
  bool live = true;
  while (live) {
    auto now = static_cast<uint64_t>(sim::MonotonicMicros());
    int timeout_ms = -1;
    if (m.NextDue() != UINT64_MAX) {
      timeout_ms = m.NextDue() <= now ? 0 : static_cast<int>((m.NextDue() - now + 999) / 1000);
    }
    pollfd p{in->fd(), POLLIN, 0};
    poll(&p, 1, timeout_ms);
    now = static_cast<uint64_t>(sim::MonotonicMicros());
    frames.clear();
    if (g_signal) {
      m.End(now, ermjoy::JoyEnd::kSignal, &frames);
      live = false;
    } else {
      live = in->ReadAvailable(&m, now, &frames);
    }
    for (const auto& f : frames) out(f, t0);
    if (!dry_run) {  // the bus's other traffic is not ours
      hal::CanFrame sink;
      while (c.Port()->Receive(&sink)) {
      }
    }
  }
  Print(JoySummary(m.counters(), m.end(), send_failed));
  return JoyStatus(m.counters(), m.end(), send_failed);
}

int CmdJoystick(Ctx& c) {
  const auto& a = c.args;
  if (std::find(a.begin(), a.end(), "--device") != a.end()) return CmdJoystickDevice(c);
  double d[3] = {0, 0, 0};
  if (a.size() < 3 || !ParseDouble(a[0], &d[0]) || !ParseDouble(a[1], &d[1]) || !ParseDouble(a[2], &d[2])) {
    return Usage("joystick A B R [--deadman] [--duration S]   (deflections -1..1)");
  }
  int8_t q[3];
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(d[i]) > 1.0) return Usage("joystick deflections are -1..1");
    q[i] = erm_master::UnitToJoy(static_cast<float>(d[i]));
  }
  uint8_t seq = 0;
  if (!SeqOf(a, &seq)) return Usage("bad --seq (0..255)");
  const bool deadman = Flag(a, "--deadman");
  std::string v;
  double duration = 0.0;
  if (Option(a, "--duration", &v) && (!ParseDouble(v, &duration) || duration < 0 || duration > 600)) {
    return Usage("bad --duration (0..600 s)");
  }
  if (duration <= 0.0) return SendHost(c, erm_master::HostCommand::Joystick(seq, q[0], q[1], q[2], deadman));
  // A held joystick: repeat at the protocol's rate (the master stops after 150 ms without one),
  // then release.
  const int64_t end = sim::MonotonicMicros() + static_cast<int64_t>(duration * 1e6);
  long long sent = 0;
  while (sim::MonotonicMicros() < end) {
    if (c.Port()->Send(erm_master::EncodeHostCommand(kMasterNode, erm_master::HostCommand::Joystick(seq, q[0], q[1], q[2], deadman)))) ++sent;
    seq = static_cast<uint8_t>(seq + 1);
    hal::CanFrame sink;
    while (c.Port()->Receive(&sink)) {
    }
    timespec ts{0, static_cast<long>(erm_master::kJoystickRepeatUs) * 1000};
    nanosleep(&ts, nullptr);
  }
  Print({{"joystick_frames", sent}, {"seconds", duration}});
  return SendHost(c, erm_master::HostCommand::JoystickStop(seq));
}

int CmdTarget(Ctx& c) {
  const auto& a = c.args;
  double al = 0, be = 0, rho = 0;
  if (a.size() < 3 || !ParseDouble(a[0], &al) || !ParseDouble(a[1], &be) || !ParseDouble(a[2], &rho)) {
    return Usage("target ALPHA_DEG BETA_DEG RHO_MM");
  }
  // The ranges a scenario's target has (README); the master checks its workspace on top.
  if (std::fabs(al) > 180.0 || be < -90.0 || be > 0.0 || rho < 0.0 || rho > 600.0) {
    return Usage("target out of range: ALPHA -180..180 deg, BETA -90..0 deg, RHO 0..600 mm");
  }
  uint8_t seq = 0;
  if (!SeqOf(a, &seq)) return Usage("bad --seq (0..255)");
  return SendHost(c, erm_master::HostCommand::Target(seq, static_cast<float>(al), static_cast<float>(be),
                                                     static_cast<float>(rho)));
}

int SlotCommand(Ctx& c, const std::string& slot_text, bool save) {
  long long n = 0;
  if (!ParseNum(slot_text, &n) || n < 0 || n > 255) return Usage("bad preset slot " + slot_text);
  uint8_t seq = 0;
  if (!SeqOf(c.args, &seq)) return Usage("bad --seq (0..255)");
  const auto slot = static_cast<uint8_t>(n);
  return SendHost(c, save ? erm_master::HostCommand::PresetSave(seq, slot) : erm_master::HostCommand::PresetRecall(seq, slot));
}

int CmdSave(Ctx& c) { return c.args.empty() ? Usage("save N") : SlotCommand(c, c.args[0], true); }
int CmdRecall(Ctx& c) { return c.args.empty() ? Usage("recall N") : SlotCommand(c, c.args[0], false); }
int CmdPreset(Ctx& c) {
  if (c.args.size() < 2 || (c.args[0] != "save" && c.args[0] != "recall")) return Usage("preset save|recall N");
  return SlotCommand(c, c.args[1], c.args[0] == "save");
}

int SimpleCommand(Ctx& c, erm_master::HostCommandType t) {
  uint8_t seq = 0;
  if (!SeqOf(c.args, &seq)) return Usage("bad --seq (0..255)");
  return SendHost(c, erm_master::HostCommand::Simple(seq, t));
}
int CmdStop(Ctx& c) { return SimpleCommand(c, erm_master::HostCommandType::kStop); }
int CmdReset(Ctx& c) { return SimpleCommand(c, erm_master::HostCommandType::kFaultReset); }
int CmdEnable(Ctx& c) { return SimpleCommand(c, erm_master::HostCommandType::kEnable); }
int CmdDisable(Ctx& c) { return SimpleCommand(c, erm_master::HostCommandType::kDisable); }

// Prints the master's telemetry: one line per TPDO1 (pose), with the latest TPDO2 (status).
int CmdTelemetry(Ctx& c) {
  std::string v;
  long long count = 0;
  double duration = 0.0;
  const bool has_count = Option(c.args, "--count", &v);
  if (has_count && (!ParseNum(v, &count) || count < 1 || count > 1000000000LL)) return Usage("bad --count (1..1e9)");
  std::string why;
  if (!RunLength(c.args, true, has_count, &duration, &why)) return Usage("telemetry: " + why);
  const sim::CanFilter filters[2] = {
      {static_cast<uint16_t>(erm_master::kTelemetryPoseCobBase + kMasterNode), 0x7FF},
      {static_cast<uint16_t>(erm_master::kTelemetryStatusCobBase + kMasterNode), 0x7FF}};
  c.Port()->SetFilters(filters, 2);
  const int64_t t0 = sim::MonotonicMicros();
  const int64_t end = duration > 0 ? t0 + static_cast<int64_t>(duration * 1e6) : INT64_MAX;
  json status;
  long long printed = 0;
  hal::CanFrame f;
  while ((count == 0 || printed < count) && sim::MonotonicMicros() < end) {
    if (!c.Port()->ReceiveWait(&f, std::min<int64_t>(end - sim::MonotonicMicros(), 200000))) continue;
    erm_master::TelemetryStatus s;
    erm_master::TelemetryPose p;
    if (erm_master::DecodeTelemetryStatus(f, kMasterNode, &s) == erm_master::TelemetryDecode::kOk) {
      status = StatusJson(s);
    } else if (erm_master::DecodeTelemetryPose(f, kMasterNode, &p) == erm_master::TelemetryDecode::kOk) {
      json j = PoseJson(p);
      j["t"] = static_cast<double>(sim::MonotonicMicros() - t0) * 1e-6;
      if (!status.is_null()) j["status"] = status;
      Print(j);
      ++printed;
    }
  }
  return printed > 0 ? 0 : 1;
}

struct Command {
  const char* name;
  const char* usage;
  int (*fn)(Ctx&);
};

const Command kCommands[] = {
    {"monitor", "monitor --duration S | --forever [--raw]", CmdMonitor},
    {"nmt", "nmt start|stop|preop|reset|resetcomm NODE|all", CmdNmt},
    {"sdo", "sdo read NODE INDEX SUB [--real32] | sdo write NODE INDEX SUB VALUE SIZE", CmdSdo},
    {"sync", "sync --hz F --count N | --duration S | --forever", CmdSync},
    {"busload", "busload [--duration S] [--bitrate B] | busload --computed [--sync-hz F]", CmdBusload},
    {"voice", "voice WORD [--seq N] [--no-wait]   (English or Spanish; waits for the master's ack)", CmdVoice},
    {"word", "word WORD (same as voice)", CmdVoice},
    {"joystick", "joystick A B R [--deadman] [--duration S]   (deflections -1..1; repeated every 50 ms)\n"
                 "  | joystick --device /dev/input/eventN|FILE|FIFO   an evdev stick (or its raw input_event records)\n"
                 "      [--map FILE]               JSON map (README); default: gamepad sticks, BTN_TR dead-man\n"
                 "      [--alpha|--beta|--rho [-]AXIS|none]   e.g. --rho -ABS_RY\n"
                 "      [--deadman-button BTN] [--dead-zone F (0..0.5)]\n"
                 "      [--dry-run]                print the frames; a FILE replays on its time stamps at once\n"
                 "      [--grab]                   EVIOCGRAB: no other program sees the device", CmdJoystick},
    {"joy", "joy A B R [--deadman] [--duration S] (same as joystick)", CmdJoystick},
    {"target", "target ALPHA_DEG BETA_DEG RHO_MM", CmdTarget},
    {"save", "save N   (preset slot)", CmdSave},
    {"recall", "recall N", CmdRecall},
    {"preset", "preset save|recall N", CmdPreset},
    {"stop", "stop", CmdStop},
    {"reset", "reset   (fault reset)", CmdReset},
    {"enable", "enable", CmdEnable},
    {"disable", "disable", CmdDisable},
    {"telemetry", "telemetry --count N | --duration S | --forever   (decoded 0x181/0x281 of the master)", CmdTelemetry},
};

}  // namespace

int main(int argc, char** argv) {
  std::string bus = "vcan0";
  CLI::App app{"Command-line client for the ERM's CAN bus; one JSON object per line on stdout.\n"
               "Exit status: 0 done / accepted, 1 refused, no answer or no bus, 2 bad arguments.",
               "ermctl"};
  app.add_option("--bus", bus, "SocketCAN interface")->capture_default_str();
  app.require_subcommand(1);
  // Each command of the table is a subcommand; its own arguments are checked by its function
  // (before it opens the bus), so they are passed through as they are.
  for (const auto& cmd : kCommands) cli::AddPassThrough(app, cmd.name, cmd.usage);
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;
  for (const auto& cmd : kCommands) {
    Ctx c;
    c.bus = bus;
    if (cli::PassedThrough(app, cmd.name, &c.args)) return cmd.fn(c);
  }
  return 2;
}
