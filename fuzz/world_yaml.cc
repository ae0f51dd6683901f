// Fuzzes the world.yaml reader (worlds/world.h parse_world). The text stands for worlds/tiny/world.yaml, so
// that `map: map.yaml` finds the tiny world's map (the only file the harness reads).
#include <cstdint>

#include "fuzz/fuzz_util.h"
#include "worlds/world.h"

using namespace aplnav;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = fuzz::text(data, size);
  // a world naming a device or a huge file as its map would only test the file system
  if (text.find("/dev") != std::string::npos || text.find("/proc") != std::string::npos) return 0;
  World world;
  if (!fuzz::accepts([&] { world = parse_world(text, APLNAV_SOURCE_DIR "/worlds/tiny/world.yaml"); })) return 0;
  for (const Task& t : world.tasks) (void)world.task_name(t);
  for (const Area& a : world.areas) {
    if (world.find_area(a.id) < 0) fuzz::finding("an area of the world is not found by its id");
  }
  (void)world.free_fraction();
  return 0;
}
