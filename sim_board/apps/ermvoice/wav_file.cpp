#include "sim_board/apps/ermvoice/wav_file.hpp"

#include <cstring>
#include <fstream>
#include <iterator>

namespace voice {

namespace {
uint32_t U32(const unsigned char* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 | static_cast<uint32_t>(p[2]) << 16 |
         static_cast<uint32_t>(p[3]) << 24;
}
uint16_t U16(const unsigned char* p) { return static_cast<uint16_t>(p[0] | p[1] << 8); }
void Put32(std::string* s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void Put16(std::string* s, uint16_t v) {
  s->push_back(static_cast<char>(v & 0xFF));
  s->push_back(static_cast<char>(v >> 8));
}
}  // namespace

bool ReadWav16kMono(const std::string& path, std::vector<int16_t>* pcm, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto* p = reinterpret_cast<const unsigned char*>(b.data());
  if (b.size() < 12 || std::memcmp(p, "RIFF", 4) != 0 || std::memcmp(p + 8, "WAVE", 4) != 0) {
    *error = path + ": not a RIFF/WAVE file";
    return false;
  }
  bool have_fmt = false;
  for (size_t off = 12; off + 8 <= b.size();) {
    const uint32_t len = U32(p + off + 4);
    const size_t body = off + 8;
    if (body + len > b.size() && std::memcmp(p + off, "data", 4) != 0) break;
    if (std::memcmp(p + off, "fmt ", 4) == 0 && len >= 16) {
      const uint16_t format = U16(p + body), channels = U16(p + body + 2), bits = U16(p + body + 14);
      const uint32_t rate = U32(p + body + 4);
      // 0xFFFE (extensible) carries PCM too; sox writes it for some inputs.
      if ((format != 1 && format != 0xFFFE) || channels != 1 || bits != 16 || rate != 16000) {
        *error = path + ": need 16 kHz mono 16-bit PCM (have format " + std::to_string(format) + ", " +
                 std::to_string(channels) + " channels, " + std::to_string(bits) + " bits, " + std::to_string(rate) +
                 " Hz): sox IN -r 16000 -c 1 -b 16 OUT.wav";
        return false;
      }
      have_fmt = true;
    } else if (std::memcmp(p + off, "data", 4) == 0) {
      if (!have_fmt) break;
      // A streamed WAV may give a length past the end: take what is there.
      const size_t n = std::min<size_t>(len, b.size() - body) / 2;
      pcm->resize(n);
      for (size_t i = 0; i < n; ++i) (*pcm)[i] = static_cast<int16_t>(U16(p + body + 2 * i));
      return true;
    }
    off = body + len + (len & 1);
  }
  *error = path + ": no fmt/data chunk";
  return false;
}

bool WriteWav16kMono(const std::string& path, const std::vector<int16_t>& pcm, std::string* error) {
  std::string s = "RIFF";
  const auto data_len = static_cast<uint32_t>(pcm.size() * 2);
  Put32(&s, 36 + data_len);
  s += "WAVEfmt ";
  Put32(&s, 16);
  Put16(&s, 1);
  Put16(&s, 1);
  Put32(&s, 16000);
  Put32(&s, 32000);
  Put16(&s, 2);
  Put16(&s, 16);
  s += "data";
  Put32(&s, data_len);
  for (int16_t v : pcm) Put16(&s, static_cast<uint16_t>(v));
  std::ofstream out(path, std::ios::binary);
  if (!out.write(s.data(), static_cast<std::streamsize>(s.size()))) {
    *error = path + ": cannot write";
    return false;
  }
  return true;
}

}  // namespace voice
