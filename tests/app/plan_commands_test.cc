// The `aplnav plan`, `aplnav metrics` and `aplnav graph export` commands, run as a user runs them
// (app/plan_commands.cc; kept with the planner's tests).
#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <queue>

#include "tests/test_util.h"

using aplnav::test::aplnav_binary;
using aplnav::test::run;
using aplnav::test::TempDir;
using Catch::Matchers::Contains;

namespace {

std::string tiny() {
  std::string dir = APLNAV_SOURCE_DIR;
  dir.append("/worlds/tiny");
  return dir;
}

nlohmann::json run_json(const std::string& args) {
  const auto r = run(aplnav_binary() + " " + args);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  // warnings go to stderr, which run() merges: the JSON starts at the first '{'
  return nlohmann::json::parse(r.output.substr(r.output.find('{')));
}

}  // namespace

TEST_CASE("aplnav plan --json: the path, its time from its points and speeds, phi and violations") {
  const auto j = run_json("plan --world " + tiny() + " --from west --to east --json");
  REQUIRE(j["from"] == "west");
  const auto& pts = j["points"];
  REQUIRE(pts.size() == j["vertices"].size());
  double t = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double len = std::hypot(pts[i + 1][0].get<double>() - pts[i][0].get<double>(),
                                  pts[i + 1][1].get<double>() - pts[i][1].get<double>());
    t += len / pts[i][2].get<double>();
  }
  REQUIRE(j["time_s"].get<double>() == Approx(t).epsilon(1e-9));
  REQUIRE(j["violated"].empty());  // the tiny rules can all be kept from west to east
  REQUIRE(!j["roads"].empty());
  const auto base = run_json("plan --world " + tiny() + " --from west --to east --weights base --json");
  REQUIRE(base["time_s"].get<double>() < j["time_s"].get<double>());
  REQUIRE(base["cost"].get<double>() == Approx(base["time_s"].get<double>()));
}

TEST_CASE("aplnav plan: text output, and bad input exits 2 naming the problem") {
  const auto r = run(aplnav_binary() + " plan --world " + tiny() + " --from north --to west");
  REQUIRE(r.exit_code == 0);
  REQUIRE_THAT(r.output, Contains("plan north -> west") && Contains("violates") && Contains("roads"));

  const auto area = run(aplnav_binary() + " plan --world " + tiny() + " --from nowhere --to west");
  REQUIRE(area.exit_code == 2);
  REQUIRE_THAT(area.output, Contains("aplnav: error:") && Contains("no area 'nowhere'") && Contains("east"));

  TempDir dir;
  const std::string bad = dir.write("rules.yaml", "rules:\n  - {id: r1, type: one_way_road, polygon: [[1, 1], [3, 1], [3, 3]]}\n");
  const auto rules = run(aplnav_binary() + " plan --world " + tiny() + " --rules " + bad + " --from west --to east");
  REQUIRE(rules.exit_code == 2);
  REQUIRE_THAT(rules.output, Contains("rules.yaml:2") && Contains("rule 'r1'") && Contains("without direction"));

  const std::string hidden = dir.write("hidden.yaml", "rules:\n  - {id: inside_block, type: avoid, polygon: [[5.5, 3], [6.5, 3], [6.5, 5]]}\n");
  const auto warn = run(aplnav_binary() + " plan --world " + tiny() + " --rules " + hidden + " --from west --to east");
  REQUIRE(warn.exit_code == 0);
  REQUIRE_THAT(warn.output, Contains("warning") && Contains("rule 'inside_block'") && Contains("covers no edge"));

  const std::string weights = dir.write("w.json", R"({"weights": {"south_road.reward": 1}})");
  const auto w = run(aplnav_binary() + " plan --world " + tiny() + " --weights " + weights + " --from west --to east");
  REQUIRE(w.exit_code == 2);
  REQUIRE_THAT(w.output, Contains("south_road.reward") && Contains("outside its bounds"));
}

TEST_CASE("aplnav plan, metrics: inputs that were taken silently or ended in an internal error exit 2 naming the flag") {
  // a task from an area to itself has no path to judge (sim run refused it already)
  auto r = run(aplnav_binary() + " plan --world " + tiny() + " --from west --to west");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--from west and --to west name the same point"));
  // a speed far above any robot made edge costs round to zero: an internal error before
  r = run(aplnav_binary() + " plan --world " + tiny() + " --from west --to east --v-max 1e308");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("aplnav: error: maximum speed 1e+308 m/s is above 100 m/s"));
  // a folder as the weights file: an uncaught stream error before
  TempDir dir;
  r = run(aplnav_binary() + " plan --world " + tiny() + " --from west --to east --weights " + dir.path().string());
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("weights file '" + dir.path().string() + "' is a folder"));
  // an eps whose rewarded edges keep a cost that rounds to zero: an internal error before
  r = run(aplnav_binary() + " metrics --world " + tiny() + " --no-global --eps 1e-300");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("aplnav: error: eps 1e-300 is below 1e-09"));
  r = run(aplnav_binary() + " metrics --world " + tiny() + " --no-global --threads -3");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--threads -3"));
}

TEST_CASE("aplnav metrics --json: the three ratios, 1 for the base specification") {
  const auto j = run_json("metrics --world " + tiny() + " --json");
  for (const char* key : {"entropy_ratio", "time_ratio_task", "time_ratio_global"}) REQUIRE(j.contains(key));
  REQUIRE(j["entropy_ratio"].get<double>() < 1.0);
  REQUIRE(j["time_ratio_task"].get<double>() > 1.0);
  const auto base = run_json("metrics --world " + tiny() + " --weights base --json");
  REQUIRE(base["entropy_ratio"].get<double>() == 1.0);
  REQUIRE(base["time_ratio_task"].get<double>() == 1.0);
  REQUIRE(base["time_ratio_global"].get<double>() == 1.0);
  const auto text = run(aplnav_binary() + " metrics --world " + tiny());
  REQUIRE_THAT(text.output, Contains("entropy_ratio") && Contains("time_ratio_task") && Contains("time_ratio_global"));
}

TEST_CASE("aplnav graph export: an independent Dijkstra on the exported JSON reproduces plan's cost") {
  TempDir dir;
  const auto r = run(aplnav_binary() + " graph export --world " + tiny() + " -o " + dir.file("g.json"));
  REQUIRE(r.exit_code == 0);
  const auto g = nlohmann::json::parse(aplnav::test::read_file(dir.file("g.json")));
  REQUIRE(g["tasks"].size() == 6);
  // initial weights: penalties at upper, rewards at lower
  std::map<std::string, double> w;
  for (const auto& c : g["constraints"]) {
    w[c["id"]] = c["kind"] == "penalty" ? c["upper"].get<double>() : c["lower"].get<double>();
    REQUIRE(c["lower"].get<double>() <= c["upper"].get<double>());
  }
  const std::size_t n = g["vertices"].size();
  std::vector<std::vector<std::pair<std::size_t, double>>> adj(n);
  for (const auto& e : g["edges"]) {
    double c = e["time_s"].get<double>();
    for (const auto& id : e["constraints"]) c += w.at(id.get<std::string>());
    REQUIRE(c > 0.0);
    adj[e["from"].get<std::size_t>()].emplace_back(e["to"].get<std::size_t>(), c);
  }
  for (const auto& task : g["tasks"]) {
    const std::size_t s = task["from"], t = task["to"];
    std::vector<double> dist(n, 1e300);
    using Item = std::pair<double, std::size_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
    dist[s] = 0.0;
    pq.push({0.0, s});
    while (!pq.empty()) {
      const auto [d, u] = pq.top();
      pq.pop();
      if (d > dist[u]) continue;
      for (const auto& [v, c] : adj[u]) {
        if (d + c < dist[v]) {
          dist[v] = d + c;
          pq.push({dist[v], v});
        }
      }
    }
    const std::string name = task["name"];
    const auto arrow = name.find("->");
    const auto p = run_json("plan --world " + tiny() + " --from " + name.substr(0, arrow) + " --to " + name.substr(arrow + 2) + " --json");
    REQUIRE(p["source"] == s);
    REQUIRE(p["target"] == t);
    REQUIRE(p["cost"].get<double>() == Approx(dist[t]).epsilon(1e-9));
  }
}

TEST_CASE("aplnav metrics: a world without tasks has no task time ratio (n/a, JSON null)") {
  const std::string bare = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/map.yaml";
  const auto j = run_json("metrics --world " + bare + " --rules none --json");
  REQUIRE(j.contains("time_ratio_task"));
  CHECK(j["time_ratio_task"].is_null());
  const auto text = run(aplnav_binary() + " metrics --world " + bare + " --rules none");
  CHECK(text.exit_code == 0);
  CHECK_THAT(text.output, Contains("time_ratio_task    n/a"));
}

TEST_CASE("aplnav plan: where the endpoints snapped is printed, a start in an obstacle is refused") {
  const auto text = run(aplnav_binary() + " plan --world " + tiny() + " --from west --to 10.9,3.1");
  REQUIRE(text.exit_code == 0);
  CHECK_THAT(text.output, Contains("from      point of interest (") && Contains("to        (10.900, 3.100) -> vertex"));
  const auto j = run_json("plan --world " + tiny() + " --from west --to 10.9,3.1 --json");
  CHECK(j["to_snap"]["requested"][0].get<double>() == 10.9);
  CHECK(j["to_snap"]["distance_m"].get<double>() >= 0.0);
  const auto bad = run(aplnav_binary() + " plan --world " + tiny() + " --from 0.01,0.01 --to east");
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.output, Contains("aplnav: error:") && Contains("--from 0.01,0.01: the point lies in"));
}

TEST_CASE("aplnav plan: --snap-tolerance bounds the areas' points of interest and the points x,y alike") {
  // the tiny world's points of interest lie up to 0.64 m from their vertices; (2, 5) lies 0.707 m from its own
  const auto area = run(aplnav_binary() + " plan --world " + tiny() + " --from west --to east --snap-tolerance 0.1");
  CHECK(area.exit_code == 2);
  CHECK_THAT(area.output, Contains("endpoint area 'west' lies farther than the snap tolerance (0.1 m)") &&
                              Contains("raise --snap-tolerance") && Contains("aplnav world check"));
  const auto point = run(aplnav_binary() + " plan --world " + tiny() + " --from 2.0,5.0 --to east --snap-tolerance 0.7");
  CHECK(point.exit_code == 2);
  CHECK_THAT(point.output, Contains("--from 2.0,5.0: the nearest graph vertex (1.500, 4.500) is 0.707 m away, farther "
                                    "than the snap tolerance 0.700 m"));
  // the default, two lattice steps, takes both
  const auto ok = run(aplnav_binary() + " plan --world " + tiny() + " --from 2.0,5.0 --to east");
  CHECK(ok.exit_code == 0);
  CHECK_THAT(ok.output, Contains("from      (2.000, 5.000) -> vertex 43 at (1.500, 4.500), 0.707 m"));
  const auto bad = run(aplnav_binary() + " plan --world " + tiny() + " --from west --to east --snap-tolerance nan");
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.output, Contains("--snap-tolerance"));
}
