// Long (CTest label `long`, `make test-long`): every facility task driven with the initial
// specification of the typical rules, as `aplnav sim batch` runs them.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "tests/test_util.h"

using aplnav::test::aplnav_binary;
using aplnav::test::run;

TEST_CASE("aplnav sim batch: all 72 facility tasks reach their goals without collision, on time and on track") {
  const auto r = run(aplnav_binary() + " sim batch -j 2 --json");
  INFO(r.output.substr(0, 2000));
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  CHECK(j["tasks"] == 72);
  CHECK(j["reached_without_collision"] == 72);
  CHECK(j["time_ratio_max"].get<double>() <= 1.8);  // stop-and-turn corners cost time the plan does not count (1.68 measured)
  CHECK(j["cross_track_max_m"].get<double>() <= 0.2 * 0.2812 + 1e-3);  // the tracker's bound for the diffdrive
  for (const auto& run : j["runs"]) {
    INFO(run["task"]);
    CHECK(run["mujoco_warnings"].empty());
  }
}
