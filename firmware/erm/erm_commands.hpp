#pragma once
// Commands of the ERM human interface (ERM paper, section 5.1): six voice words, a
// joystick, plus absolute targets, camera presets and stop.  Plain data, fixed size: the
// master node fills them from CAN frames.
#include <cstdint>

namespace erm {

// Words: up/arriba and down/abajo move beta, left/izquierda and right/derecha move alpha,
// in/dentro and out/fuera move rho.  Each moves the optic tip by a fixed distance.
enum class VoiceWord : uint8_t { kUnknown = 0, kUp, kDown, kLeft, kRight, kIn, kOut };

// English or Spanish, ASCII case-insensitive, no surrounding blanks; anything else
// (including nullptr and overlong text) is kUnknown.
VoiceWord ParseVoiceWord(const char* text);
const char* VoiceWordName(VoiceWord w);

enum class CommandType : uint8_t {
  kNone = 0,
  kVoice,         // word
  kJoystick,      // joy_* and deadman
  kAbsolute,      // alpha_rad, beta_rad, rho_mm
  kPresetSave,    // slot: store the present camera position
  kPresetRecall,  // slot: move to a stored position
  kStop,          // freeze the desired trajectory where it is
};

constexpr int kVoiceWordCapacity = 16;

struct ErmCommand {
  CommandType type = CommandType::kNone;
  char word[kVoiceWordCapacity] = {};  // kVoice, NUL-terminated
  // kJoystick: deflections in [-1, 1]; +1 = full speed left (alpha up), up (tip rises),
  // in (deeper).  deadman: the enabling switch is held; released = stop.
  float joy_alpha = 0.0F;
  float joy_beta = 0.0F;
  float joy_rho = 0.0F;
  bool deadman = false;
  // kAbsolute.
  float alpha_rad = 0.0F;
  float beta_rad = 0.0F;
  float rho_mm = 0.0F;
  // kPresetSave / kPresetRecall.
  uint8_t slot = 0;

  static ErmCommand Voice(const char* text);
  static ErmCommand Joystick(float alpha, float beta, float rho, bool deadman_held);
  static ErmCommand Absolute(float alpha_rad, float beta_rad, float rho_mm);
  static ErmCommand PresetSave(uint8_t slot);
  static ErmCommand PresetRecall(uint8_t slot);
  static ErmCommand Stop();
};

}  // namespace erm
