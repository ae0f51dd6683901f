#include "worlds/image_io.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdint>
#include <fstream>
#include <iterator>

#include <catch2/catch.hpp>
#include <png.h>

#include "tests/test_util.h"
#include "worlds/errors.h"

using aplnav::InputError;
using aplnav::read_image;
using aplnav::test::TempDir;

TEST_CASE("pgm: P2 with comments and maxval 255 reads exactly") {
  TempDir dir;
  const auto path = dir.write("a.pgm", "P2\n# a comment\n3 2\n255\n0 10 20\n# more\n254 255 128\n");
  const auto img = read_image(path);
  REQUIRE(img.width == 3);
  REQUIRE(img.height == 2);
  REQUIRE(img.channels == 1);
  CHECK(img.pixels == std::vector<std::uint8_t>{0, 10, 20, 254, 255, 128});
}

TEST_CASE("pgm: P5 round trip through write_pgm") {
  TempDir dir;
  const std::vector<std::uint8_t> grey{0, 50, 100, 150, 200, 250};
  aplnav::write_pgm(dir.file("b.pgm"), 2, 3, grey, "test");
  const auto img = read_image(dir.file("b.pgm"));
  CHECK(img.width == 2);
  CHECK(img.height == 3);
  CHECK(img.pixels == grey);
}

TEST_CASE("pgm: maxval other than 255 is scaled to 0..255") {
  TempDir dir;
  const auto path = dir.write("c.pgm", "P2 2 1 15 0 15\n");
  CHECK(read_image(path).pixels == std::vector<std::uint8_t>{0, 255});
}

TEST_CASE("pgm: 16-bit P5 is scaled to 8 bits") {
  TempDir dir;
  std::string data = "P5\n2 1\n65535\n";
  data += std::string("\x00\x00\xff\xff", 4);
  CHECK(read_image(dir.write("d.pgm", data)).pixels == std::vector<std::uint8_t>{0, 255});
}

TEST_CASE("pgm: truncated rasters and headers are errors naming the file") {
  TempDir dir;
  const auto p5 = dir.write("t5.pgm", "P5\n4 4\n255\n" + std::string(10, '\x7f'));
  REQUIRE_THROWS_WITH(read_image(p5), Catch::Contains("t5.pgm") && Catch::Contains("truncated") &&
                                          Catch::Contains("needs 16 bytes"));
  const auto p2 = dir.write("t2.pgm", "P2\n2 2\n255\n1 2 3\n");
  REQUIRE_THROWS_WITH(read_image(p2), Catch::Contains("truncated") && Catch::Contains("found 3"));
  const auto hdr = dir.write("th.pgm", "P5\n4\n");
  REQUIRE_THROWS_WITH(read_image(hdr), Catch::Contains("header is truncated"));
  const auto big = dir.write("tv.pgm", "P2 1 1 10 11\n");
  REQUIRE_THROWS_WITH(read_image(big), Catch::Contains("above maxval"));
}

TEST_CASE("image: missing, empty and unsupported files are errors") {
  TempDir dir;
  REQUIRE_THROWS_AS(read_image(dir.file("nope.pgm")), InputError);
  REQUIRE_THROWS_WITH(read_image(dir.write("e.pgm", "")), Catch::Contains("empty"));
  // formats beside PGM and PNG go through GraphicsMagick, which names what is wrong
  REQUIRE_THROWS_WITH(read_image(dir.write("f.gif", "GIF89a....")), Catch::Contains("f.gif: cannot read the image"));
  REQUIRE_THROWS_WITH(read_image(dir.write("g.ppm", "P6\n10 10\n255\nabc")), Catch::Contains("g.ppm: cannot read the image"));
}

TEST_CASE("png: grey, RGB and RGBA round trip through write_png") {
  TempDir dir;
  for (int channels : {1, 3, 4}) {
    std::vector<std::uint8_t> px(static_cast<std::size_t>(5 * 4 * channels));
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint8_t>(i * 7);
    const auto path = dir.file("img" + std::to_string(channels) + ".png");
    aplnav::write_png(path, 5, 4, channels, px);
    const auto img = read_image(path);
    CHECK(img.width == 5);
    CHECK(img.height == 4);
    CHECK(img.channels == channels);
    CHECK(img.has_alpha == (channels == 4));
    CHECK(img.pixels == px);
  }
}

TEST_CASE("png: a truncated file is an error, not a crash") {
  TempDir dir;
  std::vector<std::uint8_t> px(64 * 64 * 3);
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint8_t>((i * 2654435761u) >> 24);
  aplnav::write_png(dir.file("full.png"), 64, 64, 3, px);
  const std::string bytes = aplnav::test::read_file(dir.file("full.png"));
  const auto cut = dir.write("cut.png", bytes.substr(0, bytes.size() / 2));
  REQUIRE_THROWS_WITH(read_image(cut), Catch::Contains("cut.png") && Catch::Contains("truncated or corrupt"));
}

namespace {

// Writes a PNG of one row with libpng directly, for colour types write_png does not produce.
void write_raw_png(const std::string& path, int width, int color_type, int bit_depth,
                   const std::vector<png_color>& palette, std::vector<std::uint8_t> row) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  REQUIRE(f);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, f);
  png_set_IHDR(png, info, width, 1, bit_depth, color_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (!palette.empty()) png_set_PLTE(png, info, palette.data(), static_cast<int>(palette.size()));
  png_write_info(png, info);
  png_write_row(png, row.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
}

}  // namespace

TEST_CASE("png: samples as map_server sees them (palette indices, grey+alpha as RGBA, low-bit grey scaled)") {
  TempDir dir;
  // a palette image keeps its indices, whatever colours the palette holds
  write_raw_png(dir.file("p.png"), 3, PNG_COLOR_TYPE_PALETTE, 8, {{255, 255, 255}, {0, 0, 0}, {9, 9, 9}}, {0, 1, 2});
  const auto pal = read_image(dir.file("p.png"));
  CHECK(pal.channels == 1);
  CHECK(pal.pixels == std::vector<std::uint8_t>{0, 1, 2});
  // grey + alpha becomes RGBA with the grey replicated
  write_raw_png(dir.file("ga.png"), 2, PNG_COLOR_TYPE_GRAY_ALPHA, 8, {}, {10, 200, 30, 0});
  const auto ga = read_image(dir.file("ga.png"));
  CHECK(ga.channels == 4);
  CHECK(ga.has_alpha);
  CHECK(ga.pixels == std::vector<std::uint8_t>{10, 10, 10, 200, 30, 30, 30, 0});
  // 1-bit grey is scaled to 0 and 255
  write_raw_png(dir.file("bw.png"), 8, PNG_COLOR_TYPE_GRAY, 1, {}, {0b10100000});
  const auto bw = read_image(dir.file("bw.png"));
  CHECK(bw.pixels == std::vector<std::uint8_t>{255, 0, 255, 0, 0, 0, 0, 0});
}

namespace {

// CRC-32 of PNG chunks (ISO 3309), bit by bit: enough for a test's few bytes.
std::uint32_t crc32(const std::string& bytes) {
  std::uint32_t c = 0xffffffffu;
  for (const unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return c ^ 0xffffffffu;
}

void put32(std::string& s, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s[at + static_cast<std::size_t>(i)] = static_cast<char>((v >> (24 - 8 * i)) & 0xff);
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

// Reads `path` in a child process whose address space is capped at 1 GiB; returns 0 if the reader
// refused it with an InputError that says "truncated" or "exceeds" (the size cap), 1 for any other
// outcome (e.g. out of memory).
int read_under_memory_cap(const std::string& path) {
  const pid_t pid = fork();
  if (pid == 0) {
    // AddressSanitizer maps terabytes of shadow memory up front, so under `make test-asan` the address
    // space is not capped (the refusal and its message are still checked)
    if (!kAddressSanitizer) {
      rlimit cap{1u << 30, 1u << 30};
      setrlimit(RLIMIT_AS, &cap);
    }
    try {
      read_image(path);
    } catch (const InputError& e) {
      const std::string what = e.what();
      _exit(what.find("truncated") != std::string::npos || what.find("exceeds") != std::string::npos ? 0 : 1);
    } catch (...) {
      _exit(1);
    }
    _exit(1);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 2;
}

}  // namespace

TEST_CASE("image: a header that declares far more pixels than the file holds is refused before memory is taken") {
  TempDir dir;
  // PGM, raw and plain: 100000 x 100000 declared, 10 bytes given (10 GB if allocated first)
  const auto p5 = dir.write("huge5.pgm", "P5\n100000 100000\n255\n" + std::string(10, 'x'));
  CHECK(read_under_memory_cap(p5) == 0);
  CHECK_THROWS_WITH(read_image(p5), Catch::Contains("huge5.pgm") && Catch::Contains("exceeds the 256 million pixels"));
  // below the size cap, the file's own size refuses it
  const auto p5b = dir.write("big5.pgm", "P5\n12000 12000\n255\n" + std::string(10, 'x'));
  CHECK(read_under_memory_cap(p5b) == 0);
  CHECK_THROWS_WITH(read_image(p5b), Catch::Contains("big5.pgm") && Catch::Contains("truncated"));
  const auto p2 = dir.write("huge2.pgm", "P2\n100000 100000\n255\n1 2 3 4 5\n");
  CHECK(read_under_memory_cap(p2) == 0);
  // PNG: a real 1 x 1 image whose IHDR is rewritten to 100000 x 100000 (with its CRC)
  const std::string small = dir.file("one.png");
  aplnav::write_png(small, 1, 1, 1, {128});
  std::ifstream in(small, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  REQUIRE(bytes.substr(12, 4) == "IHDR");
  put32(bytes, 16, 100000);
  put32(bytes, 20, 100000);
  put32(bytes, 29, crc32(bytes.substr(12, 17)));
  const auto png = dir.write("huge.png", bytes);
  CHECK(read_under_memory_cap(png) == 0);
  CHECK_THROWS_WITH(read_image(png), Catch::Contains("huge.png") && Catch::Contains("exceeds the 256 million pixels"));
  put32(bytes, 16, 12000);
  put32(bytes, 20, 12000);
  put32(bytes, 29, crc32(bytes.substr(12, 17)));
  const auto png_b = dir.write("big.png", bytes);
  CHECK(read_under_memory_cap(png_b) == 0);
  CHECK_THROWS_WITH(read_image(png_b), Catch::Contains("big.png") && Catch::Contains("more than a"));
  // a real, highly compressible image of the same kind still reads
  aplnav::write_png(dir.file("blank.png"), 2000, 2000, 1, std::vector<std::uint8_t>(2000 * 2000, 254));
  CHECK(read_image(dir.file("blank.png")).width == 2000);
}
