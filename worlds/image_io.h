// Reading the map images ROS map_server accepts (PGM P2/P5, PNG grey/grey+alpha/RGB/RGBA/palette)
// and writing 8-bit grey images (PGM for generated maps, PNG for pictures).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace aplnav {

// An 8-bit image, rows top to bottom as stored in the file, channels interleaved.
struct Image {
  int width = 0;
  int height = 0;
  int channels = 1;        // 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA
  bool has_alpha = false;  // true for 2 and 4 channels
  std::vector<std::uint8_t> pixels;  // width * height * channels

  const std::uint8_t* pixel(int x, int y) const {
    return pixels.data() + (static_cast<std::size_t>(y) * width + x) * channels;
  }
};

// Reads a PGM (P2 or P5, any maxval up to 65535, scaled to 0..255) or a PNG, with the samples as ROS
// map_server's loader sees them: palette PNGs give their palette indices (1 channel), grey+alpha
// becomes RGBA, 16-bit samples are reduced to 8 bits, grey below 8 bits is scaled to 0..255.
// The format is detected from the file's magic bytes.
// @throws InputError naming the file if it is missing, of an unsupported format, or truncated.
Image read_image(const std::string& path);

// Writes a binary 8-bit PGM (P5). @throws InputError if the file cannot be written.
void write_pgm(const std::string& path, int width, int height, const std::vector<std::uint8_t>& grey,
               const std::string& comment = "");

// Writes an 8-bit PNG with 1 (grey), 3 (RGB) or 4 (RGBA) channels, rows top to bottom.
// @throws InputError if the file cannot be written.
void write_png(const std::string& path, int width, int height, int channels,
               const std::vector<std::uint8_t>& pixels);

}  // namespace aplnav
