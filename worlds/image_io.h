// Reading the map images ROS map_server accepts (PGM P2/P5, PNG grey/grey+alpha/RGB/RGBA/palette)
// and writing 8-bit grey images (PGM for generated maps, PNG for pictures).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace aplnav {

// Whose map server to imitate when reading a map image and turning it into occupancy values: ROS 1's
// map_server (SDL_image; the default, as aplnav has always read maps) or ROS 2 Nav2's map_server
// (GraphicsMagick). They agree on trinary grey maps and differ in details listed at image_to_grid().
enum class MapConvention { kRos1, kNav2 };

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

// Reads a map image. PGM (P2 or P5, any maxval up to 65535, scaled to 0..255) and PNG are read by our
// own readers, with the samples as the map server of `convention` sees them: grey+alpha becomes
// RGBA, 16-bit samples are reduced to 8 bits, grey below 8 bits is scaled to 0..255; palette PNGs
// give their palette indices (1 channel) under ROS 1 (SDL_image does so) and their colours under
// Nav2 (GraphicsMagick does so), where a tRNS chunk also becomes an alpha channel. Every other format
// GraphicsMagick reads (BMP, GIF, JPEG, TIFF, PPM, ...: what Nav2's map_server loads) goes through
// GraphicsMagick, giving grey (1 channel) for grey images and RGB otherwise, plus alpha when the image
// has one; a file of several frames gives its first. The format is detected from the file's content.
// Sizes are checked before pixels are decoded: at most 100000 pixels a side and kMaxImagePixels in all.
// @throws InputError naming the file if it is missing, of an unreadable format, too large, or truncated.
Image read_image(const std::string& path, MapConvention convention = MapConvention::kRos1);

// A map image's size and layout, as read_image_rows() gives it before the first row.
struct ImageHeader {
  int width = 0;
  int height = 0;
  int channels = 1;
  bool has_alpha = false;
  // the rows hold one byte per pixel, what the caller's PixelReducer made of it (read_image_rows)
  bool reduced = false;
};
using ImageStart = std::function<void(const ImageHeader&)>;
// Row y (0 is the top row) of width * channels bytes (width bytes when the header says `reduced`),
// valid only during the call.
using ImageRow = std::function<void(int y, const std::uint8_t* pixels)>;
// What a caller keeps of a pixel (channels bytes as the header describes them), in one byte: an image
// that cannot be read row by row is then held at one byte a pixel (see read_image_rows).
using PixelReducer = std::function<std::uint8_t(const std::uint8_t* pixel)>;

// read_image() a row at a time: `start` once with the size, after the checks and before any row, then
// `row` for each row from the top. PGM and non-interlaced PNG are decoded through a buffer of a row (and
// 64 KiB), so that a map load holds the grid it builds and little else. An interlaced PNG is complete
// only after its last pass: with a `reduce`, each pass's pixels are reduced as they arrive into one
// byte a pixel, and `row` gets those bytes (ImageHeader::reduced); only the even rows wait for the last
// pass, so the image costs half a byte a pixel whatever its channels. Without one it is decoded whole first. The GraphicsMagick formats are
// decoded whole first. @throws InputError as read_image().
void read_image_rows(const std::string& path, MapConvention convention, const ImageStart& start,
                     const ImageRow& row, const PixelReducer& reduce = nullptr);

// read_image() and read_image_rows() from bytes in memory, PGM and PNG only; `name` stands for the file
// in messages. @throws InputError as read_image(), or if the bytes are neither PGM nor PNG.
Image decode_image(const std::uint8_t* data, std::size_t size, const std::string& name,
                   MapConvention convention = MapConvention::kRos1);
void decode_image_rows(const std::uint8_t* data, std::size_t size, const std::string& name,
                       MapConvention convention, const ImageStart& start, const ImageRow& row);

// The most pixels a map image may have (about 16000 x 16000: 800 m square at 5 cm cells).
inline constexpr long long kMaxImagePixels = 256LL * 1000 * 1000;

// Writes a binary 8-bit PGM (P5). @throws InputError if the file cannot be written.
void write_pgm(const std::string& path, int width, int height, const std::vector<std::uint8_t>& grey,
               const std::string& comment = "");

// Writes an 8-bit PNG with 1 (grey), 3 (RGB) or 4 (RGBA) channels, rows top to bottom.
// @throws InputError if the file cannot be written.
void write_png(const std::string& path, int width, int height, int channels,
               const std::vector<std::uint8_t>& pixels);
// The same PNG as bytes in memory (what write_png writes).
std::vector<std::uint8_t> encode_png(int width, int height, int channels, const std::vector<std::uint8_t>& pixels);

}  // namespace aplnav
