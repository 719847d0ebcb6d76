#pragma once
// Host only: the one WAV layout ermvoice takes (RIFF, PCM, 16 kHz, mono, 16-bit).  Anything
// else is refused with the reason, never resampled silently: `sox in.wav -r 16000 -c 1 -b 16
// out.wav` converts.
#include <cstdint>
#include <string>
#include <vector>

namespace voice {

bool ReadWav16kMono(const std::string& path, std::vector<int16_t>* pcm, std::string* error);
bool WriteWav16kMono(const std::string& path, const std::vector<int16_t>& pcm, std::string* error);

}  // namespace voice
