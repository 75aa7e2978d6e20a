// A PNG encoder for tests (zlib), independent of the decoder under test
// (OpenImageIO's libpng reader).
#pragma once

#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

namespace fringe::testing {

// A PNG of w x h pixels, `channels` 1 (grey), 2 (grey + alpha), 3 (RGB) or
// 4 (RGBA), 8 or 16 bits;
// value(x, y, c) in 0..1 with row y = 0 at the top.
inline std::string EncodePng(int w, int h, int channels, int bits,
                             const std::function<double(int, int, int)>& value) {
  const auto be32 = [](std::string* s, std::uint32_t v) {
    for (int i = 3; i >= 0; --i) s->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  const auto chunk = [&](std::string* png, const char* type, const std::string& data) {
    be32(png, static_cast<std::uint32_t>(data.size()));
    const std::string body = type + data;
    png->append(body);
    be32(png, static_cast<std::uint32_t>(
                  crc32(0, reinterpret_cast<const Bytef*>(body.data()), body.size())));
  };
  static constexpr int kColourType[4] = {0, 4, 2, 6};
  const int max = (1 << bits) - 1;
  std::string raw;
  for (int y = 0; y < h; ++y) {
    raw.push_back(0);  // filter: none
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c) {
        const auto q = static_cast<std::uint32_t>(std::lround(value(x, y, c) * max));
        if (bits == 16) raw.push_back(static_cast<char>(q >> 8));
        raw.push_back(static_cast<char>(q & 0xff));
      }
  }
  uLongf size = compressBound(raw.size());
  std::string packed(size, '\0');
  compress2(reinterpret_cast<Bytef*>(packed.data()), &size,
            reinterpret_cast<const Bytef*>(raw.data()), raw.size(), 6);
  packed.resize(size);
  std::string ihdr;
  be32(&ihdr, static_cast<std::uint32_t>(w));
  be32(&ihdr, static_cast<std::uint32_t>(h));
  ihdr += {static_cast<char>(bits), static_cast<char>(kColourType[channels - 1]), 0, 0, 0};
  std::string png = "\x89PNG\r\n\x1a\n";
  chunk(&png, "IHDR", ihdr);
  chunk(&png, "IDAT", packed);
  chunk(&png, "IEND", "");
  return png;
}

}  // namespace fringe::testing
