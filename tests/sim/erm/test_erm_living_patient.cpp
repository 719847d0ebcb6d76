// The ERM on a living patient: one case per failure the still-patient controller had
// (breathing during a move, knocked trocars, unasked depth, "in" with a long estimate, first
// estimates far off), in-process in lockstep exactly as erm_sim runs them, judged on the
// plant's ground truth (the summary's true-pose metrics).
#include <cmath>
#include <cstdio>
#include <string>

#include "CppUTest/TestHarness.h"
#include "sim_board/apps/erm_sim/erm_scenario.hpp"

using nlohmann::json;

namespace {

// Fig. 14's placement: optic at alpha 0, beta -48.1 deg, rho 200 mm about (600, 0, 150).
json Base(double duration_s, double first_error_mm) {
  return json{{"name", "living"},
              {"duration_s", duration_s},
              {"fulcrum_mm", {600.0, 0.0, 150.0}},
              {"initial", {{"alpha_deg", 0.0}, {"beta_deg", -48.1}, {"rho_mm", 200.0}}},
              {"rho_estimate_error_mm", first_error_mm},
              {"metrics", {{"hold_after_s", 0.0}}},
              {"commands", json::array()}};
}

json Breathing(double amp_mm, double period_s) {
  return json{{"amplitude_mm", amp_mm}, {"period_s", period_s}, {"direction", {0.0, 0.0, 1.0}}};
}

json Target(double t, const char* key, double value, bool relative = false) {
  json c{{"time_s", t}, {"type", "target"}, {key, value}};
  if (relative) c["relative"] = true;
  return c;
}

json Word(double t, const char* w) { return json{{"time_s", t}, {"type", "voice"}, {"word", w}}; }

// A campaign case's scenario (tools/campaign --case K --seed S --print): its random placement
// (rho 170-230 mm, drawn from seed), first error, breath and settle band.
json CampaignCase(double duration_s, double first_error_mm, int seed, const json& breathing) {
  json s = Base(duration_s, first_error_mm);
  s.erase("initial");
  s.erase("fulcrum_mm");
  s["placement"] = {{"rho_mm", {170.0, 230.0}}};
  s["seed"] = seed;
  s["breathing"] = breathing;
  s["metrics"]["settle_band_deg"] = 0.3;
  return s;
}

json BreathingAt(double amp_mm, double period_s, const json& direction, double phase_deg) {
  json b = Breathing(amp_mm, period_s);
  b["direction"] = direction;
  b["phase_deg"] = phase_deg;
  return b;
}

json Run(const json& scenario) {
  erm_sim::RunOptions o;
  o.time_tasks = false;
  return erm_sim::RunScenario(erm_sim::ParseScenario(scenario, "living"), o).summary;
}

double Num(const json& j, const char* k) { return j.at(k).get<double>(); }

void CheckSafe(const json& j, const char* what) {
  std::printf("\n%s: faults %s, saturated %d, peak speed %.2f, unasked %.2f mm, tip margin %.1f mm, view rms %.3f/%.3f deg, "
              "rho %.1f (sigma %.1f) / true %.1f mm",
              what, j["faults"].dump().c_str(), j["saturated"].get<bool>() ? 1 : 0, Num(j, "peak_speed_fraction"),
              Num(j, "max_unasked_insertion_mm"), Num(j, "deepest_tip_margin_mm"), Num(j, "rms_alpha_dev_deg"),
              Num(j, "rms_beta_dev_deg"), Num(j, "rho_estimate_mm"), Num(j["fulcrum_estimate"], "sigma_along_mm"),
              Num(j, "rho_true_mm"));
  CHECK_TRUE(j["faults"].empty());
  CHECK_EQUAL(std::string("run"), j["master_state"].get<std::string>());
  CHECK_FALSE(j["saturated"].get<bool>());
  CHECK_TRUE(Num(j, "max_unasked_insertion_mm") <= 2.0);
  CHECK_TRUE(Num(j, "deepest_tip_margin_mm") >= 0.0);
  CHECK_TRUE(j["all_moves_reached"].get<bool>());
}

}  // namespace

TEST_GROUP(ErmLivingPatient){};

// Fig. 14's move on a patient breathing +-1..5 mm (0.25 Hz), first estimate right or 50 mm off:
// used to latch rho_estimate_out_of_range or a d1 following error, or saturate d1.
TEST(ErmLivingPatient, Fig14MoveWhileBreathing) {
  for (double amp : {1.0, 2.0, 5.0}) {
    for (double err : {0.0, 50.0}) {
      json s = Base(8.0, err);
      s["acquisition"] = false;  // the paper's start
      s["breathing"] = Breathing(amp, 4.0);
      s["metrics"]["settle_band_deg"] = 0.3;
      s["commands"].push_back(Target(1.0, "beta_deg", -43.1));
      const json j = Run(s);
      CheckSafe(j, "fig14 while breathing");
      CHECK_TRUE(Num(j, "rms_alpha_dev_deg") <= 0.3);
      CHECK_TRUE(Num(j, "rms_beta_dev_deg") <= 0.3);
      CHECK_TRUE(Num(j, "settle_time_s") <= 5.0 * 0.6 + 1.0);
      // The estimate is never thrown: within its own stated uncertainty of the truth.
      CHECK_TRUE(std::fabs(Num(j, "rho_estimate_mm") - Num(j, "rho_true_mm")) <=
                 2.0 * Num(j["fulcrum_estimate"], "sigma_along_mm") + amp);
    }
  }
}

// The voice session's first words on a breathing patient: used to fault on the first word.
TEST(ErmLivingPatient, WordsWhileBreathing) {
  json s = Base(16.0, 0.0);
  s["breathing"] = Breathing(5.0, 4.0);
  s["metrics"]["settle_band_deg"] = 0.3;
  for (int i = 0; i < 3; ++i) {
    s["commands"].push_back(Word(1.0 + 4.5 * i, i == 0 ? "left" : i == 1 ? "abajo" : "right"));
  }
  CheckSafe(Run(s), "words while breathing");
}

// Knocked trocar: 3 mm sideways saturated d1; 8-15 mm steps (or 15 mm in 50 ms) latched a d1
// following error and left the view 1-2 deg off.
TEST(ErmLivingPatient, KnockedTrocar) {
  struct Knock {
    double mm, rise_s;
  };
  for (const Knock k : {Knock{3.0, 0.0}, Knock{8.0, 0.0}, Knock{15.0, 0.0}, Knock{15.0, 0.05}}) {
    // 18 s: the knock widens sigma, so after the hold settles the acquisition wiggle (6 s)
    // relearns the depth; the final pose is judged after it.
    json s = Base(18.0, 0.0);
    s["commands"].push_back(Target(1.0, "beta_deg", -43.1));
    s["bumps"] = json::array({json{{"time_s", 6.0}, {"displacement_mm", {0.0, k.mm, 0.0}}, {"rise_time_s", k.rise_s}}});
    s["metrics"]["hold_after_s"] = 8.5;  // from 2.5 s after the knock
    const json j = Run(s);
    CheckSafe(j, "knocked trocar");
    CHECK_TRUE(std::fabs(Num(j["final"], "beta_deg") + 43.1) <= 0.1);
    CHECK_TRUE(std::fabs(Num(j["final"], "alpha_deg")) <= 0.1);
    CHECK_TRUE(Num(j, "rms_alpha_dev_deg") <= 0.1);
  }
}

// alpha moves of 38-60 deg with the estimate 20-50 mm off pushed the tip 8-37 mm along the
// optic, unasked: the plan now follows the estimate as it converges.
TEST(ErmLivingPatient, AlphaMoveWithAWrongEstimateAsksNoDepth) {
  for (double err : {-50.0, -20.0, 20.0, 50.0}) {
    for (double da : {38.0, 60.0}) {
      // tau from the planned arc (eq. 13): 60 deg with the estimate 50 mm long is 6.4 s, 5 tau
      // + settling.
      json s = Base(40.0, err);
      s["acquisition"] = false;  // learn on the move itself
      s["commands"].push_back(Target(1.0, "alpha_deg", da, true));
      const json j = Run(s);
      CheckSafe(j, "alpha move, estimate off");
      CHECK_TRUE(std::fabs(Num(j, "rho_estimate_mm") - Num(j, "rho_true_mm")) <= 2.0);
    }
  }
}

// "in" with the estimate 50 mm long took the true tip 45-50 mm past the limit: the limit is now
// checked on the deepest the tip may be.
TEST(ErmLivingPatient, InWithALongEstimateNeverPassesTheLimit) {
  json s = Base(60.0, 50.0);
  s["initial"]["rho_mm"] = 150.0;  // true tip 250 mm deep, 15 mm from the 265 mm limit
  s["acquisition"] = false;
  for (int i = 0; i < 12; ++i) s["commands"].push_back(Word(1.0 + 4.5 * i, i % 2 == 0 ? "in" : "dentro"));
  const json j = Run(s);
  CheckSafe(j, "in with a long estimate");
  CHECK_TRUE(Num(j["host"], "rejected") >= 1.0);  // refused, counted, never past the limit
}

// A first estimate 90 mm long refused every target (the robot never moved or learnt); 90 mm
// short latched insertion_limit before Run.  Now both start, learn the depth from the
// acquisition wiggle (a still patient) and take moves.
TEST(ErmLivingPatient, FirstEstimate90mmOff) {
  for (double err : {90.0, -90.0}) {
    json s = Base(20.0, err);
    s["initial"]["rho_mm"] = 180.0;
    s["commands"].push_back(Word(9.0, "left"));
    s["commands"].push_back(Word(13.5, "in"));
    const json j = Run(s);
    CheckSafe(j, "first estimate 90 mm off");
    DOUBLES_EQUAL(Num(j, "rho_true_mm"), Num(j, "rho_estimate_mm"), 2.0);
    CHECK_TRUE(Num(j["host"], "accepted") == 2.0);
  }
}

// The acquisition wiggle on a breathing patient, no command at all: the 2 Hz lock-in
// separates the depth from breaths of 2.5-8 s up to 10 mm (vertical and lateral), from a first
// estimate 40 mm off either way.  Judged on the plant: rho against the breath's mean fulcrum in
// the holds after the wiggle, the true view held.
TEST(ErmLivingPatient, AcquisitionLearnsTheDepthOnABreathingPatient) {
  struct Breath {
    double amp_mm, period_s;
    double dir[3];
  };
  const Breath breaths[] = {{5.0, 4.0, {0.0, 0.0, 1.0}}, {10.0, 2.5, {0.0, 0.0, 1.0}}, {8.0, 8.0, {0.0, 1.0, 0.3}}};
  for (const Breath& b : breaths) {
    for (double err : {40.0, -40.0}) {
      json s = Base(20.0, err);
      json br = Breathing(b.amp_mm, b.period_s);
      br["direction"] = {b.dir[0], b.dir[1], b.dir[2]};
      s["breathing"] = br;
      s["metrics"]["settle_band_deg"] = 0.3;
      const json j = Run(s);
      CheckSafe(j, "acquisition while breathing");
      std::printf(" | breath %.1f mm %.1f s, first error %+.0f mm: rho rms %.2f mm over %d samples",
                  b.amp_mm, b.period_s, err, Num(j, "rms_rho_error_breathing_mm"),
                  j["breathing_hold_samples"].get<int>());
      CHECK_TRUE(j["breathing_hold_samples"].get<int>() > 0);
      CHECK_TRUE(Num(j, "rms_rho_error_breathing_mm") <= 3.0);
      CHECK_TRUE(Num(j, "rms_alpha_dev_deg") <= 0.3 && Num(j, "rms_beta_dev_deg") <= 0.3);
    }
  }
}

// A move while the wiggle runs on a fast, deep breath (campaign seed 7 case 92: 8.7 mm
// vertical at 2.03 s, the first estimate 40.5 mm long, "arriba" at 1 s during the acquisition):
// the correction ran at its speed cap and its request turned round at every PI sample, the
// planner's speed going from +cap to -cap at once, and d1 reversed at full duty (saturated twice,
// motor speed 0.90 of the limit).  In a move at the cap a reversal of that speed is limited
// (to 1.0 v_max): no saturation (peak 0.77).
TEST(ErmLivingPatient, AMoveOnAFastDeepBreathDoesNotSaturateD1) {
  json s = CampaignCase(12.0, 40.5, 650424, BreathingAt(8.74, 2.03, {0.0, 0.0, 1.0}, 85.4));
  s["commands"] = {Word(1.0, "arriba"), Word(5.59, "right")};
  const json j = Run(s);
  CheckSafe(j, "a move on a fast, deep breath");
  CHECK_TRUE(Num(j, "peak_speed_fraction") <= 0.85);  // 0.90 before
}

// A knock during the first acquisition on a patient breathing 9.4 mm whom the robot has held
// for only 0.5 s (campaign seed 2 case 6): the patient's motion level, learnt while holding,
// was 0.9 mm, and the beta move's windows after the knock read the breath as depth (rho 55 mm
// long in two windows, 76 mm RMS while breathing).  A knock before 2 s of hold weighs the
// windows as if the patient breathed 5 mm until a hold shows what it does.
TEST(ErmLivingPatient, AKnockBeforeThePatientWasWatchedTeachesNoBreathAsDepth) {
  json s = CampaignCase(13.28, 14.1, 457833, BreathingAt(9.36, 5.27, {1.0, 0.0, 0.3}, 54.9));
  s["commands"] = {Target(1.0, "beta_deg", 5.92, true)};
  s["bumps"] = {{{"time_s", 3.28}, {"displacement_mm", {2.33, -10.41, 6.82}}, {"rise_time_s", 0.0}}};
  const json j = Run(s);
  CheckSafe(j, "a knock before the patient was watched");
  std::printf(" | rho rms breathing %.2f mm", Num(j, "rms_rho_error_breathing_mm"));
  CHECK_TRUE(Num(j, "rms_rho_error_breathing_mm") <= 3.0);
}

// An "out" word during the acquisition on a patient breathing 8.6 mm at 4.3 s (campaign seed 4
// case 52): the PI samples at once when a command arrives, and the lock-in, counting samples
// rather than the time each stands for, gave its instrument a mean through which the breath
// leaked (8.8 mm RMS while breathing).  Weighed by time: 0.84 mm.
TEST(ErmLivingPatient, AWordDuringTheAcquisitionLeaksNoBreathIntoTheDepth) {
  json s = CampaignCase(12.0, 2.9, 182912, BreathingAt(8.56, 4.31, {0.0, 1.0, 0.3}, 47.6));
  s["commands"] = {Word(1.0, "right"), Word(4.64, "out")};
  const json j = Run(s);
  CheckSafe(j, "a word during the acquisition");
  std::printf(" | rho rms breathing %.2f mm", Num(j, "rms_rho_error_breathing_mm"));
  CHECK_TRUE(j["breathing_hold_samples"].get<int>() > 0);
  CHECK_TRUE(Num(j, "rms_rho_error_breathing_mm") <= 1.5);
}
