// The graph as JSON (planner/graph_export.h): every vertex, edge, constraint and task, consistent with
// the scenario it came from.
#include "planner/graph_export.h"

#include <catch2/catch.hpp>

#include "tests/planner/test_worlds.h"
#include "tests/test_util.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::planner;

TEST_CASE("graph export: vertices, edges with their constraints, constraints with their bounds, tasks") {
  ScenarioOptions o;
  o.world = testing::tiny_dir();
  const Scenario s = Scenario::load(o);
  const nlohmann::ordered_json j = graph_json(s);
  CHECK(j["world"] == "tiny");
  CHECK(j["rules"] == s.rules_path());
  CHECK(j["eps"] == 0.01);
  REQUIRE(j["vertices"].size() == static_cast<std::size_t>(s.graph().num_vertices()));
  REQUIRE(j["edges"].size() == static_cast<std::size_t>(s.graph().num_edges()));
  REQUIRE(j["constraints"].size() == static_cast<std::size_t>(s.constraints().size()));
  CHECK(j["tasks"].size() == s.graph().tasks().size());
  // each edge lists exactly the constraints whose edge sets hold it
  std::vector<std::size_t> counted(static_cast<std::size_t>(s.constraints().size()), 0);
  for (const auto& e : j["edges"]) {
    const int id = e["id"];
    CHECK(e["from"] == s.graph().edge(id).from);
    CHECK(e["time_s"] == s.graph().edge(id).time_s);
    for (const auto& c : e["constraints"]) ++counted[static_cast<std::size_t>(s.constraints().find(c))];
  }
  for (int k = 0; k < s.constraints().size(); ++k) {
    CHECK(counted[static_cast<std::size_t>(k)] == s.constraints()[k].edges.size());
    CHECK(j["constraints"][static_cast<std::size_t>(k)]["edges"] == s.constraints()[k].edges.size());
    CHECK(j["constraints"][static_cast<std::size_t>(k)]["upper"] == s.constraints()[k].upper);
  }

  // written on one line, read back equal; an unwritable path is an input error
  test::TempDir dir;
  write_graph_json(s, dir.file("g.json"));
  CHECK(nlohmann::ordered_json::parse(test::read_file(dir.file("g.json"))) == j);
  // streamed as nlohmann would dump the tree, byte for byte
  CHECK(test::read_file(dir.file("g.json")) == j.dump() + "\n");
  CHECK_THROWS_AS(write_graph_json(s, "/nonexistent/dir/g.json"), InputError);
}
