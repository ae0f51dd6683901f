// The memory a map load takes (issue 15, item 1): at most twice the grid it builds, counted two ways that
// do not depend on the clock: the peak of the bytes live through operator new (this executable replaces
// it), and the peak resident set (VmHWM, reset through /proc/self/clear_refs) over the resident set before.
// A PGM and a non-interlaced PNG with four channels are read a row at a time into the grid; the decoded
// image (up to four bytes a cell) is never held whole. An interlaced PNG, complete only after its last
// pass, is held as one byte a cell until then.
#include <catch2/catch.hpp>

#include <malloc.h>
#include <png.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "tests/test_util.h"
#include "worlds/image_io.h"
#include "worlds/occupancy_map.h"

// AddressSanitizer keeps its own operator new (its nothrow and aligned forms cannot be mixed with ours), so
// under `make test-asan` only the resident set is checked
#if defined(__SANITIZE_ADDRESS__)
#define APLNAV_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define APLNAV_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef APLNAV_COUNT_ALLOCATIONS
#define APLNAV_COUNT_ALLOCATIONS 1
#endif

namespace {

std::atomic<long long> g_live{0};
std::atomic<long long> g_peak{0};

// counted by the block's usable size, so that delete needs no header (and a block from another
// allocator, e.g. a sanitizer's nothrow new, is freed correctly)
[[maybe_unused]] void* counted_alloc(std::size_t n) {
  void* p = std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  const long long live = g_live += static_cast<long long>(malloc_usable_size(p));
  long long peak = g_peak.load();
  while (live > peak && !g_peak.compare_exchange_weak(peak, live)) {
  }
  return p;
}

[[maybe_unused]] void counted_free(void* p) {
  if (!p) return;
  g_live -= static_cast<long long>(malloc_usable_size(p));
  std::free(p);
}

// KiB of a /proc/self/status line ("VmHWM:", "VmRSS:"), or -1
long long status_kib(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) == 0) return std::atoll(line.c_str() + key.size());
  }
  return -1;
}

bool reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

std::string write_map(const aplnav::test::TempDir& dir, const std::string& image) {
  return dir.write("map.yaml", "image: " + image +
                                   "\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                                   "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
}

// Loads the map and checks both peaks against the grid's bytes.
void check_load(const std::string& yaml, int width, int height) {
  const long long grid_bytes = static_cast<long long>(width) * height;
  const bool rss = reset_peak_rss();
  const long long rss_before = status_kib("VmRSS:");
  const long long live_before = g_live.load();
  g_peak = live_before;
  const aplnav::OccupancyGrid grid = aplnav::load_map(yaml);
  const long long peak_bytes = g_peak.load() - live_before;
  REQUIRE(grid.width() == width);
  REQUIRE(grid.height() == height);
  INFO("peak of live allocations " << peak_bytes << " bytes for a grid of " << grid_bytes);
  if (APLNAV_COUNT_ALLOCATIONS) CHECK(peak_bytes <= 2 * grid_bytes);
  if (rss && rss_before > 0) {
    const long long hwm = status_kib("VmHWM:");
    INFO("peak resident set " << hwm << " KiB, " << rss_before << " KiB before the load");
    // under AddressSanitizer each 8 bytes of memory also take a byte of shadow memory
    const double bound = (APLNAV_COUNT_ALLOCATIONS ? 2.0 : 2.0 * 9.0 / 8.0) * static_cast<double>(grid_bytes);
    CHECK(static_cast<double>((hwm - rss_before) * 1024) <= bound);
  } else {
    WARN("/proc/self/clear_refs cannot be written here: only the allocations are counted");
  }
}

}  // namespace

#if APLNAV_COUNT_ALLOCATIONS
void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void operator delete(void* p) noexcept { counted_free(p); }
void operator delete[](void* p) noexcept { counted_free(p); }
void operator delete(void* p, std::size_t) noexcept { counted_free(p); }
void operator delete[](void* p, std::size_t) noexcept { counted_free(p); }
#endif

TEST_CASE("a PGM map loads within twice its grid's memory") {
  aplnav::test::TempDir dir;
  const int w = 4000, h = 3000;
  {
    std::vector<std::uint8_t> grey(static_cast<std::size_t>(w) * h);
    for (std::size_t i = 0; i < grey.size(); ++i) grey[i] = (i / 7919) % 3 == 0 ? 0 : 254;
    aplnav::write_pgm(dir.file("map.pgm"), w, h, grey);
  }
  check_load(write_map(dir, "map.pgm"), w, h);
}

TEST_CASE("an RGBA PNG map loads within twice its grid's memory, not the four bytes a cell of its image") {
  aplnav::test::TempDir dir;
  const int w = 2000, h = 1500;
  {
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(w) * h * 4);
    for (std::size_t i = 0; i < rgba.size(); ++i) rgba[i] = i % 4 == 3 ? 255 : ((i / 4) / 5003) % 2 ? 250 : 10;
    aplnav::write_png(dir.file("map.png"), w, h, 4, rgba);
  }
  check_load(write_map(dir, "map.png"), w, h);
}

namespace {

// An RGBA PNG written by libpng directly, Adam7-interlaced or not.
void write_rgba_png(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgba,
                    bool interlaced) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  REQUIRE(f);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, f);
  png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_RGB_ALPHA,
               interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(rgba.data() + static_cast<std::size_t>(y) * width * 4);
  }
  png_write_image(png, rows.data());  // all seven passes when interlaced
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
}

// pixels of every class: free, occupied, unknown and, with alpha below 255, what the ROS 1 rules make of it
std::vector<std::uint8_t> mixed_rgba(int width, int height) {
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(width) * height * 4);
  for (std::size_t i = 0; i < rgba.size(); ++i) rgba[i] = static_cast<std::uint8_t>((i * 2654435761u) >> 24);
  return rgba;
}

}  // namespace

TEST_CASE("an interlaced RGBA PNG loads cell for cell as its plain twin, within twice its grid's memory") {
  aplnav::test::TempDir dir;
  // small sizes where some of Adam7's seven passes are empty, then odd ones
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {2, 3}, {7, 5}, {9, 17}, {61, 33}}) {
    const auto rgba = mixed_rgba(w, h);
    write_rgba_png(dir.file("i.png"), w, h, rgba, true);
    write_rgba_png(dir.file("p.png"), w, h, rgba, false);
    const aplnav::OccupancyGrid a = aplnav::load_map(write_map(dir, "i.png"));
    const aplnav::OccupancyGrid b = aplnav::load_map(write_map(dir, "p.png"));
    INFO(w << " x " << h);
    CHECK(a.data() == b.data());
  }
  const int w = 2001, h = 1499;
  write_rgba_png(dir.file("big.png"), w, h, mixed_rgba(w, h), true);
  check_load(write_map(dir, "big.png"), w, h);
}
