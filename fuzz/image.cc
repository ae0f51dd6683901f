// Fuzzes the PGM and PNG readers (worlds/image_io.h decode_image_rows, from memory) under both map
// conventions, and the conversion of what they give into an occupancy grid.
#include <cstdint>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "worlds/occupancy_map.h"

using namespace aplnav;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (MapConvention c : {MapConvention::kRos1, MapConvention::kNav2}) {
    Image image;
    int rows = 0;
    fuzz::accepts([&] {
      decode_image_rows(
          data, size, "fuzz.img", c,
          [&](const ImageHeader& h) {
            if (h.width <= 0 || h.height <= 0 || h.channels < 1 || h.channels > 4) fuzz::finding("bad image header");
            image.width = h.width;
            image.height = h.height;
            image.channels = h.channels;
            image.has_alpha = h.has_alpha;
            image.pixels.resize(static_cast<std::size_t>(h.width) * h.height * h.channels);
          },
          [&](int y, const std::uint8_t* p) {
            if (y != rows++) fuzz::finding("rows out of order");
            const std::size_t n = static_cast<std::size_t>(image.width) * image.channels;
            std::copy(p, p + n, image.pixels.begin() + static_cast<std::ptrdiff_t>(y * n));
          });
      if (rows != image.height) fuzz::finding("fewer rows than the header declares");
      MapMetadata meta;
      meta.resolution_m = 0.05;
      for (MapMode mode : {MapMode::kTrinary, MapMode::kScale, MapMode::kRaw}) {
        meta.mode = mode;
        (void)image_to_grid(image, meta, c);
      }
    });
  }
  return 0;
}
