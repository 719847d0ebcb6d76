// Voice-word interpreter (section 5.1): six words, English and Spanish.
#include "CppUTest/TestHarness.h"
#include "firmware/erm/erm_commands.hpp"

using erm::VoiceWord;

TEST_GROUP(ErmCommands){};

TEST(ErmCommands, SixWordsInTwoLanguages) {
  CHECK(erm::ParseVoiceWord("up") == VoiceWord::kUp);
  CHECK(erm::ParseVoiceWord("arriba") == VoiceWord::kUp);
  CHECK(erm::ParseVoiceWord("down") == VoiceWord::kDown);
  CHECK(erm::ParseVoiceWord("abajo") == VoiceWord::kDown);
  CHECK(erm::ParseVoiceWord("left") == VoiceWord::kLeft);
  CHECK(erm::ParseVoiceWord("izquierda") == VoiceWord::kLeft);
  CHECK(erm::ParseVoiceWord("right") == VoiceWord::kRight);
  CHECK(erm::ParseVoiceWord("derecha") == VoiceWord::kRight);
  CHECK(erm::ParseVoiceWord("in") == VoiceWord::kIn);
  CHECK(erm::ParseVoiceWord("dentro") == VoiceWord::kIn);
  CHECK(erm::ParseVoiceWord("out") == VoiceWord::kOut);
  CHECK(erm::ParseVoiceWord("fuera") == VoiceWord::kOut);
  CHECK(erm::ParseVoiceWord("ARRIBA") == VoiceWord::kUp);
  CHECK(erm::ParseVoiceWord("Left") == VoiceWord::kLeft);
}

TEST(ErmCommands, AnythingElseIsUnknown) {
  CHECK(erm::ParseVoiceWord(nullptr) == VoiceWord::kUnknown);
  CHECK(erm::ParseVoiceWord("") == VoiceWord::kUnknown);
  CHECK(erm::ParseVoiceWord("upp") == VoiceWord::kUnknown);
  CHECK(erm::ParseVoiceWord("u") == VoiceWord::kUnknown);
  CHECK(erm::ParseVoiceWord(" up") == VoiceWord::kUnknown);
  CHECK(erm::ParseVoiceWord("zoom") == VoiceWord::kUnknown);
  // Overlong text is never truncated into a valid word.
  const erm::ErmCommand c = erm::ErmCommand::Voice("izquierdaaaaaaaaaaaaaa");
  CHECK(erm::ParseVoiceWord(c.word) == VoiceWord::kUnknown);
  const erm::ErmCommand ok = erm::ErmCommand::Voice("fuera");
  CHECK(erm::ParseVoiceWord(ok.word) == VoiceWord::kOut);
  STRCMP_EQUAL("out", erm::VoiceWordName(VoiceWord::kOut));
}
