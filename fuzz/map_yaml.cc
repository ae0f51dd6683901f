// Fuzzes the map.yaml reader (worlds/occupancy_map.h parse_map_metadata) and, for metadata it accepts, the
// conversion of a small fixed image with those thresholds, mode and origin into a grid. No file is read:
// the image the YAML names is only resolved, not opened.
#include <cmath>
#include <cstdint>

#include "fuzz/fuzz_util.h"
#include "worlds/occupancy_map.h"

using namespace aplnav;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  MapMetadata meta;
  if (!fuzz::accepts([&] { meta = parse_map_metadata(fuzz::text(data, size), "/fuzz/map.yaml"); })) return 0;
  // what the reader promises for accepted metadata
  if (!(meta.resolution_m > 0) || !std::isfinite(meta.resolution_m) || !std::isfinite(meta.origin_m.x()) ||
      !std::isfinite(meta.origin_m.y()) || !std::isfinite(meta.origin_yaw_rad) || !(meta.free_thresh < meta.occupied_thresh) ||
      meta.free_thresh < 0 || meta.occupied_thresh > 1) {
    fuzz::finding("accepted metadata out of range");
  }
  // every grey level and alpha, in both conventions
  for (int channels : {1, 2, 4}) {
    Image image;
    image.width = 16;
    image.height = 16;
    image.channels = channels;
    image.has_alpha = channels == 2 || channels == 4;
    image.pixels.resize(static_cast<std::size_t>(16 * 16 * channels));
    for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = static_cast<std::uint8_t>(i * 37 + i / 7);
    for (MapConvention c : {MapConvention::kRos1, MapConvention::kNav2}) {
      fuzz::accepts([&] {
        const OccupancyGrid grid = image_to_grid(image, meta, c);
        int ix = 0, iy = 0;
        grid.cell_of(grid.cell_center(3, 5), ix, iy);
        if (ix != 3 || iy != 5) fuzz::finding("cell_of(cell_center(3, 5)) is not (3, 5)");
      });
    }
  }
  return 0;
}
