#include "sim_board/scenario/scenario_reader.hpp"

#include <sys/stat.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

namespace scenario {

using nlohmann::json;

namespace {

std::string Shown(const std::string& path) { return path.empty() ? "(top level)" : path; }

std::string Join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

std::string Index(const std::string& path, size_t i) { return path + "[" + std::to_string(i) + "]"; }

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Where the parser is, so a duplicate key or a number overflow can be named by its path: one
// frame per open object (its current key) or array (the index of the element being read).
struct Where {
  struct Frame {
    bool object;
    std::set<std::string> keys;
    std::string key;
    size_t index = 0;
  };
  std::vector<Frame> frames;

  std::string Path() const {
    std::string p;
    for (const Frame& f : frames) p = f.object ? (f.key.empty() ? p : Join(p, f.key)) : Index(p, f.index);
    return p;
  }
  void ElementDone() {
    if (!frames.empty() && !frames.back().object) ++frames.back().index;
  }
};

}  // namespace

Error::Error(const std::string& p, const std::string& what)
    : std::runtime_error(Shown(p) + ": " + what), path(Shown(p)), message(Shown(p) + ": " + what) {}

json ParseText(const std::string& text) {
  Where w;
  // nlohmann keeps the last of two equal keys silently: a scenario with two "duration_s" would
  // run with one the author did not mean.  The callback sees every key as it is read.
  const json::parser_callback_t cb = [&w](int, json::parse_event_t e, json& parsed) {
    switch (e) {
      case json::parse_event_t::object_start: w.frames.push_back({true, {}, {}, 0}); break;
      case json::parse_event_t::array_start: w.frames.push_back({false, {}, {}, 0}); break;
      case json::parse_event_t::key: {
        Where::Frame& f = w.frames.back();
        const std::string k = parsed.get<std::string>();
        f.key.clear();
        if (!f.keys.insert(k).second) throw Error(Join(w.Path(), k), "duplicate key");
        f.key = k;
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        w.frames.pop_back();
        w.ElementDone();
        break;
      case json::parse_event_t::value: w.ElementDone(); break;
    }
    return true;
  };
  try {
    return json::parse(text, cb);
  } catch (const json::out_of_range& e) {
    // 1e400: the lexer refuses a number beyond double's range (id 406).
    throw Error(w.Path(), std::string("number out of the range of double (") + e.what() + ")");
  } catch (const json::exception& e) {
    throw Error("(top level)", std::string("not valid JSON: ") + e.what());
  }
}

json ReadFile(const std::string& file) {
  // A directory opens as a stream on Linux and fails only on the first read (an exception from
  // the parser's stream); a FIFO blocks the open until a writer comes.  Only regular files.
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) throw Error("(file)", "cannot open " + file);
  if (!S_ISREG(st.st_mode)) {
    throw Error("(file)", file + " is " + (S_ISDIR(st.st_mode) ? "a directory" : "not a regular file"));
  }
  if (static_cast<uint64_t>(st.st_size) > kMaxFileBytes) {
    throw Error("(file)", file + " is larger than " + std::to_string(kMaxFileBytes >> 20) + " MiB");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error("(file)", "cannot open " + file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error("(file)", "cannot read " + file);
  return ParseText(text);
}

void Value::Fail(const std::string& what) const { throw Error(path_, what); }

void Value::Keys(std::initializer_list<const char*> allowed) const {
  if (!j_->is_object()) Fail("must be an object");
  for (auto it = j_->begin(); it != j_->end(); ++it) {
    bool known = false;
    for (const char* a : allowed) known = known || it.key() == a;
    if (!known) throw Error(Join(path_, it.key()), "unknown key");
  }
}

bool Value::Has(const char* key) const { return j_->is_object() && j_->contains(key); }

Value Value::operator[](const char* key) const {
  if (!j_->is_object()) Fail("must be an object");
  const auto it = j_->find(key);
  if (it == j_->end()) throw Error(Join(path_, key), "missing");
  return Value(*it, Join(path_, key));
}

size_t Value::Size(size_t min, size_t max) const {
  if (!j_->is_array()) Fail("must be an array");
  const size_t n = j_->size();
  if (n < min || n > max) {
    Fail(min == max ? "must have " + std::to_string(min) + " elements"
                    : "must have " + std::to_string(min) + " to " + std::to_string(max) + " elements");
  }
  return n;
}

Value Value::operator[](size_t i) const {
  if (!j_->is_array()) Fail("must be an array");
  if (i >= j_->size()) throw Error(Index(path_, i), "missing");
  return Value((*j_)[i], Index(path_, i));
}

double Value::Number(double lo, double hi) const {
  if (!j_->is_number()) Fail("must be a number");
  const double x = j_->get<double>();
  if (!std::isfinite(x) || x < lo || x > hi) Fail("out of range: " + Num(x) + " (allowed " + Num(lo) + " .. " + Num(hi) + ")");
  return x;
}

int64_t Value::Integer(int64_t lo, int64_t hi) const {
  if (!j_->is_number()) Fail("must be an integer");
  const auto range = [&] {
    return "out of range (allowed " + std::to_string(lo) + " .. " + std::to_string(hi) + ")";
  };
  if (j_->is_number_unsigned()) {
    const uint64_t u = j_->get<uint64_t>();
    if (u > static_cast<uint64_t>(INT64_MAX) || static_cast<int64_t>(u) > hi) Fail(std::to_string(u) + " " + range());
    if (static_cast<int64_t>(u) < lo) Fail(std::to_string(u) + " " + range());
    return static_cast<int64_t>(u);
  }
  if (j_->is_number_integer()) {
    const int64_t v = j_->get<int64_t>();
    if (v < lo || v > hi) Fail(std::to_string(v) + " " + range());
    return v;
  }
  const double x = j_->get<double>();
  if (!std::isfinite(x) || std::trunc(x) != x) Fail("must be an integer, got " + Num(x));
  // Compared as doubles first: 1e23 does not fit an int64_t and must not be cast to one.
  if (x < static_cast<double>(lo) || x > static_cast<double>(hi)) Fail(Num(x) + " " + range());
  return static_cast<int64_t>(x);
}

bool Value::Bool() const {
  if (!j_->is_boolean()) Fail("must be true or false");
  return j_->get<bool>();
}

std::string Value::String() const {
  if (!j_->is_string()) Fail("must be a string");
  return j_->get<std::string>();
}

size_t Value::OneOf(std::initializer_list<const char*> names) const {
  std::string list;
  for (const char* n : names) list += (list.empty() ? "\"" : ", \"") + std::string(n) + "\"";
  if (!j_->is_string()) Fail("must be one of " + list);
  const std::string s = j_->get<std::string>();
  size_t i = 0;
  for (const char* n : names) {
    if (s == n) return i;
    ++i;
  }
  Fail("unknown value \"" + s + "\" (one of " + list + ")");
}

void Value::Numbers(size_t n, double lo, double hi, double* out) const {
  if (!j_->is_array() || j_->size() != n) Fail("must be an array of " + std::to_string(n) + " numbers");
  for (size_t i = 0; i < n; ++i) out[i] = (*this)[i].Number(lo, hi);
}

void Value::Rotation(double* R) const {
  if (!j_->is_array() || j_->size() != 3) Fail("must be a 3x3 rotation matrix (array of 3 rows)");
  for (size_t r = 0; r < 3; ++r) (*this)[r].Numbers(3, -1.0 - 1e-6, 1.0 + 1e-6, R + 3 * r);
  double worst = 0.0;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      double dot = 0.0;  // rows a and b: R R' = I
      for (int k = 0; k < 3; ++k) dot += R[3 * a + k] * R[3 * b + k];
      worst = std::fmax(worst, std::fabs(dot - (a == b ? 1.0 : 0.0)));
    }
  }
  const double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                     R[2] * (R[3] * R[7] - R[4] * R[6]);
  if (worst > 1e-6) Fail("rows are not orthonormal (R R' differs from I by " + std::to_string(worst) + ")");
  if (det < 0.0) Fail("determinant -1: a reflection, not a rotation");
}

double Value::Number(const char* key, double lo, double hi, double def) const {
  return Has(key) ? (*this)[key].Number(lo, hi) : def;
}

int64_t Value::Integer(const char* key, int64_t lo, int64_t hi, int64_t def) const {
  return Has(key) ? (*this)[key].Integer(lo, hi) : def;
}

bool Value::Bool(const char* key, bool def) const { return Has(key) ? (*this)[key].Bool() : def; }

}  // namespace scenario
