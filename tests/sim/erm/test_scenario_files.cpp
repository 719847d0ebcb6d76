// Scenario files: every shipped file parses; bad ones are refused with the JSON path named.
#include <string>

#include "CppUTest/TestHarness.h"
#include "sim_board/apps/erm_sim/erm_scenario.hpp"

namespace {

using nlohmann::json;

json Good() {
  return json::parse(R"({
    "duration_s": 2.0,
    "fulcrum_mm": [600.0, 0.0, 150.0],
    "initial": {"alpha_deg": 0.0, "beta_deg": -48.1, "rho_mm": 200.0},
    "commands": [
      {"time_s": 0.5, "type": "voice", "word": "up"},
      {"time_s": 0.6, "type": "target", "beta_deg": -45.0},
      {"time_s": 0.7, "type": "joystick", "alpha": 0.5, "duration_s": 0.2},
      {"time_s": 0.8, "type": "voice", "word": "arriba"}
    ]})");
}

// The message ParseScenario gives, or "" if it accepted the scenario.
std::string Error(const json& j) {
  try {
    erm_sim::ParseScenario(j);
  } catch (const erm_sim::ScenarioError& e) {
    return e.message;
  }
  return "";
}

void StartsWith(const std::string& prefix, const std::string& s) {
  if (s.compare(0, prefix.size(), prefix) != 0) FAIL(("expected \"" + prefix + "...\", got \"" + s + "\"").c_str());
}

}  // namespace

TEST_GROUP(ErmScenarioFiles){};

TEST(ErmScenarioFiles, ShippedFilesParse) {
  for (const char* f : {"fig14.json", "voice_session.json", "breathing.json", "bump.json", "placement.json"}) {
    const erm_sim::Scenario s = erm_sim::LoadScenarioFile(std::string(ERM_SCENARIO_DIR) + "/" + f);
    CHECK_TRUE(s.duration_s > 0.0);
  }
  STRCMP_EQUAL("", Error(Good()).c_str());
}

TEST(ErmScenarioFiles, Fig14SetsTheEstimateError) {
  const erm_sim::Scenario s = erm_sim::LoadScenarioFile(std::string(ERM_SCENARIO_DIR) + "/fig14.json");
  DOUBLES_EQUAL(250.0, s.system.master.controller.rho_initial_mm, 1e-4);
  DOUBLES_EQUAL(200.0, s.system.plant.rho0_mm, 1e-9);
}

TEST(ErmScenarioFiles, BadFilesNameThePath) {
  json j = Good();
  j["commands"][3]["word"] = "arriva";
  STRCMP_EQUAL("commands[3].word: unknown voice word \"arriva\"", Error(j).c_str());

  j = Good();
  j["durtion_s"] = 1.0;  // unknown key
  StartsWith("durtion_s: unknown key", Error(j));

  j = Good();
  j.erase("duration_s");  // missing field
  StartsWith("duration_s: missing", Error(j));

  j = Good();
  j["initial"]["beta_deg"] = "-48";  // wrong type
  StartsWith("initial.beta_deg: must be a number", Error(j));

  j = Good();
  j["initial"]["rho_mm"] = 5000.0;  // out of range
  StartsWith("initial.rho_mm: out of range", Error(j));

  j = Good();
  j["commands"][1]["alpha"] = 1.0;  // a joystick key on a target
  StartsWith("commands[1].alpha: unknown key", Error(j));

  j = Good();
  j["commands"][2]["alpha"] = 1.5;
  StartsWith("commands[2].alpha: out of range", Error(j));

  j = Good();
  j["commands"][0]["type"] = "jump";
  StartsWith("commands[0].type: unknown command type \"jump\"", Error(j));

  j = Good();
  j["commands"][0]["time_s"] = 1.9;  // before the next one: out of order
  StartsWith("commands[1].time_s: commands must be in time order", Error(j));

  j = Good();
  j["breathing"] = {{"amplitude_mm", 5.0}, {"period_s", 4.0}, {"direction", {0.0, 0.0}}};
  StartsWith("breathing.direction: must be an array of 3", Error(j));

  j = Good();
  j["bumps"] = json::array({{{"time_s", 1.0}, {"displacement_mm", {0.0, 1.0, 0.0}}, {"size", 2}}});
  StartsWith("bumps[0].size: unknown key", Error(j));

  j = Good();
  j["fulcrum_mm"] = {2000.0, 0.0, 150.0};  // the arm cannot reach
  StartsWith("fulcrum_mm: initial wrist centre out of the arm's reach", Error(j));

  j = Good();
  j["sync_hz"] = 700.0;  // period not a whole number of ticks
  StartsWith("sync_hz:", Error(j));
}

// A random placement is a function of the seed only.
TEST(ErmScenarioFiles, PlacementIsDeterministic) {
  const std::string p = std::string(ERM_SCENARIO_DIR) + "/placement.json";
  const erm_sim::Scenario a = erm_sim::LoadScenarioFile(p, 3), b = erm_sim::LoadScenarioFile(p, 3);
  const erm_sim::Scenario c = erm_sim::LoadScenarioFile(p, 4);
  DOUBLES_EQUAL(a.system.plant.fulcrum_mm.x, b.system.plant.fulcrum_mm.x, 0.0);
  DOUBLES_EQUAL(a.system.plant.rho0_mm, b.system.plant.rho0_mm, 0.0);
  CHECK_TRUE(a.system.plant.fulcrum_mm.x != c.system.plant.fulcrum_mm.x);
}
