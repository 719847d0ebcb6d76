// The scenario reader (sim_board/scenario) on arbitrary text: it either refuses the text with
// an error naming a path, or returns a document that survives a round trip and whose every
// value, read with every accessor, either gives a value inside the bounds asked for or is
// refused with its own path.  No crash, hang, leak or sanitizer report on any input.
#include <cmath>
#include <string>

#include "sim_board/scenario/scenario_reader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

bool NamesPath(const scenario::Error& e) {
  return !e.path.empty() && e.message.compare(0, e.path.size() + 2, e.path + ": ") == 0;
}

template <typename F>
void Refused(F f) {
  try {
    f();
  } catch (const scenario::Error& e) {
    FUZZ_REQUIRE(NamesPath(e));
  }
}

void Walk(const scenario::Value& v, int depth) {
  if (depth > 64) return;
  Refused([&] {
    const double x = v.Number(-1e6, 1e6);
    FUZZ_REQUIRE(std::isfinite(x) && x >= -1e6 && x <= 1e6);
  });
  Refused([&] {
    const int64_t i = v.Integer(-1000, 1000);
    FUZZ_REQUIRE(i >= -1000 && i <= 1000 && v.json().get<double>() == static_cast<double>(i));
  });
  Refused([&] { v.Bool(); });
  Refused([&] { v.String(); });
  Refused([&] { FUZZ_REQUIRE(v.OneOf({"up", "down"}) < 2); });
  Refused([&] { v.Keys({"time_s", "type"}); });
  Refused([&] {
    double out[3];
    v.Numbers(3, -1.0, 1.0, out);
    for (double o : out) FUZZ_REQUIRE(o >= -1.0 && o <= 1.0);
  });
  Refused([&] { v["time_s"]; });
  Refused([&] { v[3]; });
  if (v.json().is_object()) {
    for (auto it = v.json().begin(); it != v.json().end(); ++it) {
      const scenario::Value child = v[it.key().c_str()];
      Walk(child, depth + 1);
    }
  } else if (v.json().is_array()) {
    for (size_t i = 0; i < v.json().size(); ++i) Walk(v[i], depth + 1);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::json j;
  try {
    j = scenario::ParseText(text);
  } catch (const scenario::Error& e) {
    FUZZ_REQUIRE(NamesPath(e));
    return 0;
  }
  // What was accepted reads back the same: no key was kept silently twice.
  const nlohmann::json back = scenario::ParseText(j.dump());
  FUZZ_REQUIRE(back == j);
  Walk(scenario::Value(j), 0);
  return 0;
}
