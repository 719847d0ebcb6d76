#include "firmware/erm/erm_commands.hpp"

namespace erm {

namespace {
char Lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

bool EqualsIgnoreCase(const char* text, const char* word) {
  int i = 0;
  for (; i < kVoiceWordCapacity; ++i) {
    if (Lower(text[i]) != word[i]) return false;
    if (word[i] == '\0') return true;
  }
  return false;
}

struct WordEntry {
  const char* text;
  VoiceWord word;
};
constexpr WordEntry kWords[] = {
    {"up", VoiceWord::kUp},       {"arriba", VoiceWord::kUp},      {"down", VoiceWord::kDown},
    {"abajo", VoiceWord::kDown},  {"left", VoiceWord::kLeft},      {"izquierda", VoiceWord::kLeft},
    {"right", VoiceWord::kRight}, {"derecha", VoiceWord::kRight},  {"in", VoiceWord::kIn},
    {"dentro", VoiceWord::kIn},   {"out", VoiceWord::kOut},        {"fuera", VoiceWord::kOut},
};
}  // namespace

VoiceWord ParseVoiceWord(const char* text) {
  if (text == nullptr) return VoiceWord::kUnknown;
  for (const WordEntry& e : kWords) {
    if (EqualsIgnoreCase(text, e.text)) return e.word;
  }
  return VoiceWord::kUnknown;
}

const char* VoiceWordName(VoiceWord w) {
  switch (w) {
    case VoiceWord::kUp: return "up";
    case VoiceWord::kDown: return "down";
    case VoiceWord::kLeft: return "left";
    case VoiceWord::kRight: return "right";
    case VoiceWord::kIn: return "in";
    case VoiceWord::kOut: return "out";
    case VoiceWord::kUnknown: break;
  }
  return "unknown";
}

ErmCommand ErmCommand::Voice(const char* text) {
  ErmCommand c;
  c.type = CommandType::kVoice;
  if (text != nullptr) {
    for (int i = 0; i < kVoiceWordCapacity - 1 && text[i] != '\0'; ++i) c.word[i] = text[i];
    // Overlong text is kept overlong (no terminator before the last byte) so it parses as
    // unknown rather than as a truncated, possibly valid, word.
    int len = 0;
    while (len < kVoiceWordCapacity && text[len] != '\0') ++len;
    if (len >= kVoiceWordCapacity - 1) c.word[kVoiceWordCapacity - 1] = '#';
  }
  return c;
}

ErmCommand ErmCommand::Joystick(float alpha, float beta, float rho, bool deadman_held) {
  ErmCommand c;
  c.type = CommandType::kJoystick;
  c.joy_alpha = alpha;
  c.joy_beta = beta;
  c.joy_rho = rho;
  c.deadman = deadman_held;
  return c;
}

ErmCommand ErmCommand::Absolute(float alpha_rad, float beta_rad, float rho_mm) {
  ErmCommand c;
  c.type = CommandType::kAbsolute;
  c.alpha_rad = alpha_rad;
  c.beta_rad = beta_rad;
  c.rho_mm = rho_mm;
  return c;
}

ErmCommand ErmCommand::PresetSave(uint8_t slot) {
  ErmCommand c;
  c.type = CommandType::kPresetSave;
  c.slot = slot;
  return c;
}

ErmCommand ErmCommand::PresetRecall(uint8_t slot) {
  ErmCommand c;
  c.type = CommandType::kPresetRecall;
  c.slot = slot;
  return c;
}

ErmCommand ErmCommand::Stop() {
  ErmCommand c;
  c.type = CommandType::kStop;
  return c;
}

}  // namespace erm
