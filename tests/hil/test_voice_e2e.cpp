// Spoken command end to end over a real SocketCAN interface: a WAV synthesized by espeak-ng
// -> ermvoice --bus -> host frame 0x201 -> erm_master (in erm_sim --bus, with erm_robot's
// drives and plant in the other process) -> the plant's ground truth moves.  The direction is
// judged against the same word given to the in-process simulation as a scripted command; a
// distractor sentence must move nothing.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "CppUTest/TestHarness.h"
#include "firmware/apps/erm_host_protocol.hpp"
#include "tests/hil/hil_support.hpp"

namespace {

using nlohmann::json;


std::string Say(const char* voice, int speed, const char* text, const char* name) {
  const std::string wav = std::string("voice_e2e_") + name + ".wav";
  const std::string cmd = std::string("espeak-ng -v ") + voice + " -s " + std::to_string(speed) + " -w voice_e2e_raw.wav \"" + text +
                          "\" && sox voice_e2e_raw.wav -r 16000 -c 1 -b 16 " + wav + " pad 0.5 0.7";
  int st = 0;
  hil::RunCommand(cmd, &st);
  CHECK_EQUAL_TEXT(0, st, ("cannot synthesize: " + cmd).c_str());
  return wav;
}

json LastJson(const std::string& text) {
  json last;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t e = text.find('\n', pos);
    if (e == std::string::npos) e = text.size();
    const std::string line = text.substr(pos, e - pos);
    if (!line.empty() && line[0] == '{') {
      json j = json::parse(line, nullptr, false);
      if (!j.is_discarded() && j.contains("final")) last = j;
    }
    pos = e + 1;
  }
  return last;
}

const std::string kScenario = std::string(VOICE_SCENARIO_DIR) + "/voice_hold.json";

// The pose the in-process simulation ends in with `word` said at 0.5 s (nullptr: no command).
json Reference(const char* word) {
  std::ifstream in(kScenario);
  json s = json::parse(in);
  s["commands"] = word == nullptr ? json::array() : json::array({{{"time_s", 0.5}, {"type", "voice"}, {"word", word}}});
  std::ofstream("voice_e2e_ref.json") << s.dump();
  int st = 0;
  const json r = LastJson(hil::RunCommand(hil::BinPath("erm_sim") + " --scenario voice_e2e_ref.json --summary", &st));
  CHECK_EQUAL(0, st);
  return r["final"];
}

// Runs erm_sim on the bus, plays the WAV through ermvoice once the master is in Run; returns
// the summary's final pose and ermvoice's decisions.
json OverTheBus(const std::string& wav, std::string* decisions, const char* threshold = nullptr) {
  sim::SocketCanPort port;
  std::string err;
  CHECK_TEXT(port.Open(hil::Interface(), &err), err.c_str());
  hil::NodeProcess sim;
  CHECK(sim.Start(hil::BinPath("erm_sim"), {"--bus", hil::Interface(), "--scenario", kScenario, "--summary"}));
  // Master in Run: its telemetry TPDO1 says so (byte 7 = MasterState 5).
  bool run = false;
  hal::CanFrame f;
  for (int i = 0; i < 200 && !run; ++i) {
    if (hil::WaitFor(&port, erm_master::kTelemetryPoseCobBase + 1, &f, 200000)) run = f.data[7] == 5;
  }
  CHECK_TEXT(run, sim.Log().c_str());
  int st = 0;
  *decisions = hil::RunCommand(hil::BinPath("ermvoice") + " --wav " + wav + " --bus " + hil::Interface() +
                       (threshold ? std::string(" --threshold ") + threshold : std::string()), &st);
  CHECK_EQUAL_TEXT(0, st, decisions->c_str());
  for (int i = 0; i < 1200 && sim.Running(); ++i) usleep(100000);
  CHECK_FALSE_TEXT(sim.Running(), "erm_sim did not finish");
  const json r = LastJson(sim.Log());
  CHECK_TEXT(r.contains("final"), sim.Log().c_str());
  return r["final"];
}

void ExpectMove(const json& got, const json& ref, const char* what) {
  const double a0 = 0.0, b0 = -45.0;
  const double da = got["alpha_deg"].get<double>() - a0, db = got["beta_deg"].get<double>() - b0;
  const double ra = ref["alpha_deg"].get<double>() - a0, rb = ref["beta_deg"].get<double>() - b0;
  std::printf("%s: over the bus dalpha %.3f dbeta %.3f deg; in-process %.3f %.3f\n", what, da, db, ra, rb);
  // The same direction, and most of the way (the spoken word lands later than 0.5 s).
  if (std::fabs(ra) > 0.5) {
    CHECK_TEXT(da * ra > 0 && std::fabs(da) > 0.5 * std::fabs(ra), what);
  } else {
    CHECK_TEXT(std::fabs(da) < 0.2, what);
  }
  if (std::fabs(rb) > 0.5) {
    CHECK_TEXT(db * rb > 0 && std::fabs(db) > 0.5 * std::fabs(rb), what);
  } else {
    CHECK_TEXT(std::fabs(db) < 0.2, what);
  }
}

}  // namespace

TEST_GROUP(VoiceEndToEnd){};

TEST(VoiceEndToEnd, CameraLeftMovesTheCameraLeft) {
  const std::string wav = Say("en-us+m3", 150, "camera left", "left");
  std::string d;
  const json got = OverTheBus(wav, &d);
  CHECK_TEXT(d.find("\"command\":\"left\"") != std::string::npos && d.find("\"sent\":true") != std::string::npos,
             d.c_str());
  ExpectMove(got, Reference("left"), "camera left");
}

TEST(VoiceEndToEnd, CamaraArribaMovesTheCameraUp) {
  // The Spanish words, spelt with en-us phones, score lower than the English ones (README):
  // this voice's "cámara arriba" scores about 0.31, so the run lowers the threshold to 0.3.
  const std::string wav = Say("es-419+m1", 125, "cámara arriba", "arriba");
  std::string d;
  const json got = OverTheBus(wav, &d, "0.3");
  CHECK_TEXT(d.find("\"command\":\"up\"") != std::string::npos && d.find("\"sent\":true") != std::string::npos,
             d.c_str());
  ExpectMove(got, Reference("arriba"), "cámara arriba");
}

TEST(VoiceEndToEnd, TheatreTalkMovesNothing) {
  const std::string wav = Say("en-us+f2", 150, "move the left clamp up a little", "distractor");
  std::string d;
  const json got = OverTheBus(wav, &d);
  CHECK_TEXT(d.find("\"sent\":true") == std::string::npos, d.c_str());
  // Where the robot ends with no command at all (voice_hold.json has no acquisition wiggle, so
  // it holds within a few hundredths of a degree), where one voice step is 3-4 degrees; a
  // distractor must stay within 0.2 deg of that.
  const json still = Reference(nullptr);
  std::printf("distractor: alpha %.3f beta %.3f deg; holding with no command %.3f %.3f\n",
              got["alpha_deg"].get<double>(), got["beta_deg"].get<double>(), still["alpha_deg"].get<double>(),
              still["beta_deg"].get<double>());
  CHECK(std::fabs(got["alpha_deg"].get<double>() - still["alpha_deg"].get<double>()) < 0.2);
  CHECK(std::fabs(got["beta_deg"].get<double>() - still["beta_deg"].get<double>()) < 0.2);
}
