#pragma once
// CiA 306 EDS reading for the host tests (STL allowed here): a small INI reader and the value
// syntax ($NODEID+..., hex, decimal), shared by the table check (test_eds.cpp) and the
// device checks over SDO (CheckDeviceAgainstEds).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <string>

#include "CppUTest/TestHarness.h"
#include "hal/can_port.hpp"

namespace eds {
using Section = std::map<std::string, std::string>;  // lower-case key -> value
using Ini = std::map<std::string, Section>;          // lower-case section -> keys

inline std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}
inline std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

inline Ini ReadIni(const std::string& path) {
  std::ifstream in(path);
  CHECK_TRUE_TEXT(in.good(), path.c_str());
  Ini ini;
  std::string line;
  std::string cur;
  while (std::getline(in, line)) {
    line = Trim(line);
    if (line.empty() || line[0] == ';') continue;
    if (line.front() == '[' && line.back() == ']') {
      cur = Lower(line.substr(1, line.size() - 2));
      CHECK_TRUE_TEXT(ini.count(cur) == 0, ("duplicate section " + cur).c_str());
      ini[cur];
      continue;
    }
    const size_t eq = line.find('=');
    CHECK_TRUE_TEXT(eq != std::string::npos, line.c_str());
    ini[cur][Lower(Trim(line.substr(0, eq)))] = Trim(line.substr(eq + 1));
  }
  return ini;
}

inline std::string Hex4(unsigned v) {
  char b[8];
  snprintf(b, sizeof b, "%04x", v);
  return b;
}

struct IntValue {
  bool node_relative = false;
  long long value = 0;
};
inline IntValue ParseInt(const std::string& text) {
  IntValue v;
  std::string s = Lower(text);
  const std::string prefix = "$nodeid+";
  if (s.compare(0, prefix.size(), prefix) == 0) {
    v.node_relative = true;
    s = s.substr(prefix.size());
  }
  char* end = nullptr;
  v.value = std::strtoll(s.c_str(), &end, 0);
  CHECK_TRUE_TEXT(end != nullptr && *end == '\0', text.c_str());
  return v;
}

inline const std::string& Get(const Section& s, const std::string& key, const std::string& where) {
  const auto it = s.find(key);
  CHECK_TRUE_TEXT(it != s.end(), (where + ": missing " + key).c_str());
  return it->second;
}


// Every object the EDS describes, checked against a running device over SDO: it exists, an
// upload gives the EDS's data type size (strings by segmented upload), const/rw objects and
// the identity hold the EDS default, ro/const refuse a write with 0x06010002, wo refuse a read
// with 0x06010001, every rw/wo object is written (with the value just read, or the EDS
// default for wo) and the answer is success or exactly the abort `rw_abort(index, sub)` says
// for this state; and every PDO mapping entry the device reports names an object the EDS
// marks PDOMapping=1 with its bit length.
//   ask(request) -> the device's SDO reply (dlc 0: none)
struct DeviceUnderTest {
  std::function<hal::CanFrame(const hal::CanFrame&)> ask;
  uint8_t node_id = 0;
  std::function<uint32_t(unsigned index, unsigned sub)> rw_abort = [](unsigned, unsigned) { return 0u; };
  std::string state;  // for messages
};

inline hal::CanFrame SdoFrame(uint8_t node, std::initializer_list<uint8_t> b) {
  hal::CanFrame f;
  f.id = static_cast<uint16_t>(0x600 + node);
  f.dlc = 8;
  int i = 0;
  for (uint8_t v : b) f.data[i++] = v;
  return f;
}
inline uint32_t Le(const uint8_t* p, int n) {
  uint32_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<uint32_t>(p[i]) << (8 * i);
  return v;
}
inline int TypeBytes(long long type) {
  switch (type) {
    case 0x1: case 0x2: case 0x5: return 1;
    case 0x3: case 0x6: return 2;
    case 0x4: case 0x7: case 0x8: return 4;
    default: return 0;  // strings
  }
}

inline void CheckDeviceAgainstEds(const Ini& ini, const DeviceUnderTest& d) {
  const uint8_t node = d.node_id;
  int checked = 0;
  int written = 0;
  for (const auto& kv : ini) {
    const std::string& sec = kv.first;
    const bool object = sec.size() >= 4 && std::all_of(sec.begin(), sec.begin() + 4, ::isxdigit) &&
                        (sec.size() == 4 || sec.compare(4, 3, "sub") == 0);
    if (!object) continue;
    const Section& s = kv.second;
    if (ParseInt(Get(s, "objecttype", sec)).value != 7) continue;  // records: their subs are checked
    const auto index = static_cast<unsigned>(std::strtoul(sec.substr(0, 4).c_str(), nullptr, 16));
    const auto sub = sec.size() > 4 ? static_cast<unsigned>(std::strtoul(sec.substr(7).c_str(), nullptr, 16)) : 0u;
    const std::string where = d.state + " " + sec;
    const long long type = ParseInt(Get(s, "datatype", sec)).value;
    const std::string access = Lower(Get(s, "accesstype", sec));
    const uint8_t lo = static_cast<uint8_t>(index & 0xFF), hi = static_cast<uint8_t>(index >> 8);
    const uint8_t sb = static_cast<uint8_t>(sub);
    const hal::CanFrame up = d.ask(SdoFrame(node, {0x40, lo, hi, sb, 0, 0, 0, 0}));
    CHECK_TRUE_TEXT(up.dlc == 8 && up.id == 0x580 + node, ("no reply to an upload: " + where).c_str());
    ++checked;
    if (access == "wo") {
      CHECK_TRUE_TEXT(up.data[0] == 0x80 && Le(&up.data[4], 4) == 0x06010001, where.c_str());
    } else if (type == 0x9) {
      // Segmented upload of the string, compared with the EDS default.
      CHECK_TRUE_TEXT(up.data[0] == 0x41, ("string not segmented: " + where).c_str());
      const uint32_t size = Le(&up.data[4], 4);
      std::string text;
      for (uint8_t t = 0; text.size() < size; t ^= 0x10) {
        const hal::CanFrame seg = d.ask(SdoFrame(node, {static_cast<uint8_t>(0x60 | t), 0, 0, 0, 0, 0, 0, 0}));
        CHECK_TRUE_TEXT(seg.dlc == 8 && (seg.data[0] & 0xF0) == t, where.c_str());
        text.append(reinterpret_cast<const char*>(&seg.data[1]), static_cast<size_t>(7 - ((seg.data[0] >> 1) & 7)));
        if (seg.data[0] & 1) break;
      }
      STRCMP_EQUAL_TEXT(Get(s, "defaultvalue", sec).c_str(), text.c_str(), where.c_str());
    } else {
      const int n = TypeBytes(type);
      CHECK_TRUE_TEXT(n != 0, where.c_str());
      // Expedited, size indicated, the type's size.
      CHECK_TRUE_TEXT(up.data[0] == static_cast<uint8_t>(0x43 | ((4 - n) << 2)), ("upload size/type: " + where).c_str());
      CHECK_TRUE_TEXT(Le(&up.data[1], 2) == index && up.data[3] == sub, where.c_str());
      const uint32_t v = Le(&up.data[4], n);
      const bool identity = index == 0x1000 || (index == 0x1018 && sub <= 3);
      if (access == "const" || access == "rw" || identity) {
        if (type != 0x8) {
          const IntValue def = ParseInt(Get(s, "defaultvalue", sec));
          const long long expect = def.value + (def.node_relative ? node : 0);
          const uint32_t mask = n == 4 ? 0xFFFFFFFFu : ((1u << (8 * n)) - 1u);
          CHECK_EQUAL_TEXT(static_cast<uint32_t>(expect) & mask, v, ("default: " + where).c_str());
        } else {
          float f;
          std::memcpy(&f, &v, 4);
          CHECK_TRUE_TEXT(f == std::strtof(Get(s, "defaultvalue", sec).c_str(), nullptr), ("default: " + where).c_str());
        }
      }
      if (access == "ro" || access == "const") {
        const hal::CanFrame w = d.ask(SdoFrame(node, {static_cast<uint8_t>(0x23 | ((4 - n) << 2)), lo, hi, sb,
                                                      up.data[4], up.data[5], up.data[6], up.data[7]}));
        CHECK_TRUE_TEXT(w.dlc == 8 && w.data[0] == 0x80 && Le(&w.data[4], 4) == 0x06010002, ("ro written: " + where).c_str());
      }
    }
    if (access == "rw" || access == "wo") {
      const int n = TypeBytes(type);
      uint32_t v = access == "wo" ? static_cast<uint32_t>(ParseInt(Get(s, "lowlimit", sec)).value) : Le(&up.data[4], n);
      const hal::CanFrame w = d.ask(SdoFrame(node, {static_cast<uint8_t>(0x23 | ((4 - n) << 2)), lo, hi, sb,
                                                    static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8),
                                                    static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 24)}));
      const uint32_t expect = d.rw_abort(index, sub);
      CHECK_TRUE_TEXT(w.dlc == 8, ("rw write unanswered: " + where).c_str());
      if (expect == 0) {
        CHECK_EQUAL_TEXT(0x60, w.data[0], ("rw write refused: " + where + " abort " + std::to_string(Le(&w.data[4], 4))).c_str());
      } else {
        CHECK_TRUE_TEXT(w.data[0] == 0x80 && Le(&w.data[4], 4) == expect, ("rw write in this state: " + where).c_str());
      }
      ++written;
    }
  }
  // PDO mappings the device reports name EDS objects marked mappable, with their length.
  for (unsigned map = 0x1600; map < 0x1C00; ++map) {
    if (map == 0x1800) map = 0x1A00;
    const std::string top = Hex4(map);
    if (ini.count(top) == 0) continue;
    const uint8_t lo = static_cast<uint8_t>(map & 0xFF), hi = static_cast<uint8_t>(map >> 8);
    const hal::CanFrame c = d.ask(SdoFrame(node, {0x40, lo, hi, 0, 0, 0, 0, 0}));
    const uint32_t count = c.data[4];
    for (uint32_t k = 1; k <= count; ++k) {
      const hal::CanFrame e = d.ask(SdoFrame(node, {0x40, lo, hi, static_cast<uint8_t>(k), 0, 0, 0, 0}));
      const uint32_t m = Le(&e.data[4], 4);
      const unsigned mi = m >> 16, ms = (m >> 8) & 0xFF, bits = m & 0xFF;
      std::string target = Hex4(mi);
      if (ini.count(target) && ParseInt(Get(ini.at(target), "objecttype", target)).value != 7) {
        char b[16];
        std::snprintf(b, sizeof b, "sub%x", ms);
        target += b;
      }
      CHECK_TRUE_TEXT(ini.count(target) == 1, ("mapped object missing from the EDS: " + target).c_str());
      const Section& t = ini.at(target);
      LONGS_EQUAL_TEXT(1, ParseInt(Get(t, "pdomapping", target)).value, ("mapped, not mappable: " + target).c_str());
      LONGS_EQUAL_TEXT(8 * TypeBytes(ParseInt(Get(t, "datatype", target)).value), bits, target.c_str());
    }
  }
  CHECK_TRUE(checked > 5);
  (void)written;
}

}  // namespace eds
